"""The framework's input-error class."""


class InputError(ValueError):
    """Invalid input: a campaign file, a CSV, an option.  The message names the file and the field."""
