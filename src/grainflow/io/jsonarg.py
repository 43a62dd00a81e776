"""JSON objects given on the command line (``--params``, ``--scene``) or stored as the
text of a netCDF attribute (``material``, ``params``)."""

import json

__all__ = ["json_attr", "parse_json_object"]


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


def json_attr(attrs, key):
    """The JSON object stored as text in attribute ``key`` of ``attrs`` (a dict or netCDF
    attrs; a dict value is taken as is), or None if it is absent or not a JSON object."""
    value = attrs.get(key)
    if isinstance(value, str):
        try:
            value = json.loads(value)
        except json.JSONDecodeError:
            return None
    return value if isinstance(value, dict) else None
