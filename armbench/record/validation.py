"""A small JSON Schema validator for the keywords armbench's schemas use (no dependency).

Supported: ``type`` (a name or a list of names), ``properties``, ``required``,
``additionalProperties: false``, ``items``, ``minItems``, ``maxItems``, ``minimum``, ``maximum``,
``enum`` and ``const``. Any other keyword raises, so a schema never passes by being misunderstood.
"""

from __future__ import annotations

from typing import Any

_ANNOTATIONS = {"$schema", "title", "description", "$comment"}
_CHECKED = {"type", "properties", "required", "additionalProperties", "items", "minItems",
            "maxItems", "minimum", "maximum", "enum", "const"}


def _is_type(value: Any, name: str) -> bool:
    if name == "null":
        return value is None
    if name == "boolean":
        return isinstance(value, bool)
    if name == "integer":
        return isinstance(value, int) and not isinstance(value, bool)
    if name == "number":
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    if name == "string":
        return isinstance(value, str)
    if name == "array":
        return isinstance(value, list)
    if name == "object":
        return isinstance(value, dict)
    raise ValueError(f"unknown JSON Schema type {name!r}")


def validate(instance: Any, schema: dict[str, Any], where: str = "$") -> list[str]:
    """Returns the list of violations of schema by instance (empty when valid).

    Each violation names its location as a path such as ``$.entities[0].cubes[1].size.x``.

    Raises:
        ValueError: when the schema uses a keyword this validator does not implement.
    """
    unknown = set(schema) - _ANNOTATIONS - _CHECKED
    if unknown:
        raise ValueError(f"{where}: unsupported JSON Schema keywords {sorted(unknown)}")
    errors: list[str] = []
    types = schema.get("type")
    if types is not None:
        names = [types] if isinstance(types, str) else types
        if not any(_is_type(instance, n) for n in names):
            return [f"{where}: expected {' or '.join(names)}, got {type(instance).__name__}"]
    if "enum" in schema and instance not in schema["enum"]:
        errors.append(f"{where}: {instance!r} is not one of {schema['enum']}")
    if "const" in schema and instance != schema["const"]:
        errors.append(f"{where}: {instance!r} is not {schema['const']!r}")
    if _is_type(instance, "number"):
        if "minimum" in schema and instance < schema["minimum"]:
            errors.append(f"{where}: {instance} < minimum {schema['minimum']}")
        if "maximum" in schema and instance > schema["maximum"]:
            errors.append(f"{where}: {instance} > maximum {schema['maximum']}")
    if isinstance(instance, dict):
        errors += _validate_object(instance, schema, where)
    if isinstance(instance, list):
        if "minItems" in schema and len(instance) < schema["minItems"]:
            errors.append(f"{where}: {len(instance)} items < minItems {schema['minItems']}")
        if "maxItems" in schema and len(instance) > schema["maxItems"]:
            errors.append(f"{where}: {len(instance)} items > maxItems {schema['maxItems']}")
        if "items" in schema:
            for i, item in enumerate(instance):
                errors += validate(item, schema["items"], f"{where}[{i}]")
    return errors


def _validate_object(instance: dict, schema: dict[str, Any], where: str) -> list[str]:
    errors = [f"{where}: missing required field {k!r}"
              for k in schema.get("required", ()) if k not in instance]
    properties = schema.get("properties", {})
    additional = schema.get("additionalProperties", True)
    if not isinstance(additional, bool):
        raise ValueError(f"{where}: only additionalProperties true/false is supported")
    if additional is False:
        errors += [f"{where}: unexpected field {k!r}" for k in instance if k not in properties]
    for key, sub in properties.items():
        if key in instance:
            errors += validate(instance[key], sub, f"{where}.{key}")
    return errors
