"""HTML and Markdown reports: the campaign report (``render``) and the comparison report."""
from .render import render

__all__ = ["render"]
