"""JSON objects given on the command line (``--params``, ``--scene``)."""

import json

__all__ = ["parse_json_object"]


def parse_json_object(text, name="--params"):
    """A JSON object given on the command line as a dict ({} for None); ValueError naming the option."""
    if text is None:
        return {}
    try:
        value = json.loads(text)
    except json.JSONDecodeError as err:
        raise ValueError(f"{name} is not valid JSON: {err}") from None
    if not isinstance(value, dict):
        raise ValueError(f"{name} must be a JSON object, got {type(value).__name__}")
    return value
