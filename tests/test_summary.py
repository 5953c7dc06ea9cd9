"""Text for people: number formats and tables."""
import math

from rsm_tune.summary import number, pvalue, table


def test_number_and_pvalue_formats():
    assert number(1234.56789) == "1234.57" and number(0.000123456, ".3g") == "0.000123"
    assert number(None) == "" and number(math.nan) == "" and number(math.inf) == ""
    assert pvalue(0.00009) == "< 0.0001" and pvalue(0.0123456) == "0.0123" and pvalue(None) == ""


def test_table_aligns_first_column_left_and_others_right():
    text = table(["name", "value"], [["a", 1], ["long name", 22]])
    lines = text.splitlines()
    assert lines[0] == "name       value" and set(lines[1]) == {"-"} and len(lines[1]) == len(lines[0])
    assert lines[2] == "a              1" and lines[3] == "long name     22"
