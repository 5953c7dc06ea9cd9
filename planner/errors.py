"""The planner package's one input-error class."""


class PlanInputError(ValueError):
    """Invalid input to the planner: a workshop file, a parameter, a start or goal.

    The message names the file (when there is one) and the field, so that a
    command line can print it on one line.
    """
