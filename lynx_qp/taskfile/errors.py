"""Validation of a task file's mapping, with every schema error put in the file's own words:
the key path as written (dots and [i]), what is allowed and the value received."""

from __future__ import annotations

import types
import typing
from typing import Any

from pydantic import BaseModel, ValidationError

from .._fields import show
from ..controllers import CONTROLLER_TYPES, DEFAULT_CONTROLLER
from ..exceptions import TaskFileError
from .references import REFERENCE_TYPES
from .schema import TaskFileBase, task_file_model

_VECTOR_KEYS = ("center", "normal", "velocity", "to")
_KIND_WORDS = {
    "float_type": "a number",
    "float_parsing": "a number",
    "int_type": "an integer",
    "bool_type": "true or false",
    "string_type": "a string",
    "list_type": "a list",
    "model_type": "a mapping",
    "model_attributes_type": "a mapping",
    "dict_type": "a mapping",
    "finite_number": "a finite number",
}
_TAGGED: dict[str, dict[str, Any]] = {"controller": CONTROLLER_TYPES, "reference": REFERENCE_TYPES}
"""Top-level keys whose mapping is chosen by its `type` from a registry."""


def _tag(key: str, data: dict[str, Any]) -> Any:
    mapping = data.get(key)
    default = DEFAULT_CONTROLLER if key == "controller" else None
    return mapping.get("type", default) if isinstance(mapping, dict) else None


def _models_in(annotation: Any) -> list[type[BaseModel]]:
    """The pydantic models an annotation can hold (through Optional, unions, Annotated, lists
    and the values of mappings)."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    found: list[type[BaseModel]] = []
    if typing.get_origin(annotation) in (typing.Union, types.UnionType, typing.Annotated, list, dict):
        for argument in typing.get_args(annotation):
            found.extend(_models_in(argument))
    return found


def _keyed(annotation: Any) -> bool:
    """Whether an annotation is a mapping of names (dict[str, ...], optional or annotated): the
    key path then holds one of the user's names before the inner model's keys."""
    if typing.get_origin(annotation) is dict:
        return True
    if typing.get_origin(annotation) in (typing.Union, types.UnionType, typing.Annotated):
        return any(_keyed(argument) for argument in typing.get_args(annotation))
    return False


def _model_at(loc: tuple[Any, ...], data: dict[str, Any]) -> type[BaseModel] | None:
    """The model of the mapping at key path `loc` of the input data, if there is one."""
    model: type[BaseModel] = task_file_model()
    name_next = False
    here: Any = data
    for depth, part in enumerate(loc):
        here = here.get(part) if isinstance(here, dict) else here[part] if _indexes(here, part) else None
        if isinstance(part, int) or name_next:  # a list index, or a user's name in a mapping
            name_next = False
            continue
        if depth == 0 and part in _TAGGED:
            tag = _tag(part, data)
            entry = _TAGGED[part].get(tag) if isinstance(tag, str) else None
            if entry is None:
                return None
            model = entry.options
            continue
        field = model.model_fields.get(part)
        inner = _models_in(field.annotation) if field is not None else []
        if not inner:
            return None
        model = _tagged_member(inner, here)
        name_next = field is not None and _keyed(field.annotation)
    return model


def _indexes(value: Any, part: Any) -> bool:
    return isinstance(value, list) and isinstance(part, int) and 0 <= part < len(value)


def _tagged_member(members: list[type[BaseModel]], value: Any) -> type[BaseModel]:
    """The member of a union that the file's mapping names by its `type` (a nested tagged union:
    reference.orientation), else the first."""
    tag = value.get("type") if isinstance(value, dict) else None
    for member in members:
        field = member.model_fields.get("type")
        if tag is not None and field is not None and tag in getattr(field.annotation, "__args__", ()):
            return member
    return members[0]


def _accepted_keys(loc: tuple[Any, ...], data: dict[str, Any]) -> list[str]:
    """The keys accepted in the mapping at `loc` (a path of the input data)."""
    model = _model_at(loc, data)
    return list(model.model_fields) if model is not None else []


def _required(loc: tuple[Any, ...], data: dict[str, Any]) -> list[str]:
    model = _model_at(loc, data)
    if model is None:
        return []
    return [name for name, field in model.model_fields.items() if field.is_required()]


def _member_label(part: Any) -> bool:
    """Whether a loc part is pydantic's label of a union member (list[...], literal[...], bool,
    GuideModel), not a key: the schema's keys are lower-case identifiers other than type names."""
    if not isinstance(part, str):
        return False
    return not part.isidentifier() or part[0].isupper() or part in ("bool", "int", "float", "str", "list", "dict")


def _keys_of_the_file(loc: tuple[Any, ...], data: Any) -> tuple[Any, ...]:
    """`loc` as the file's own key path: without a tagged union's tag (controller.qp.damping)
    or the labels of a plain union's members (controller.rest.list[...]), which pydantic adds."""
    kept: list[Any] = []
    here: Any = data
    for part in loc:
        if _member_label(part) and not (isinstance(here, dict) and part in here):  # a key of the file is kept
            continue
        if isinstance(here, dict):
            if part in here:
                kept.append(part)
                here = here[part]
            elif (len(kept) == 1 and kept[0] in _TAGGED and part in _TAGGED[kept[0]]) or here.get("type") == part:
                continue  # the tag (of a registry's union, or of a nested one: reference.orientation)
            else:
                kept.append(part)  # a missing key
                here = None
        elif isinstance(here, list) and isinstance(part, int):
            kept.append(part)
            here = here[part] if 0 <= part < len(here) else None
        else:
            break  # below a value of the file: only members' labels
    return tuple(kept)


def path_text(loc: tuple[Any, ...]) -> str:
    """A key path as the file writes it: controller.guide.gain, reference.points[2]."""
    text = ""
    for part in loc:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    return text or "(top level)"


def _message(error: Any, data: dict[str, Any]) -> tuple[tuple[Any, ...], str]:
    """(key path, message) of one pydantic error, in the task file's own words."""
    loc = _keys_of_the_file(tuple(error["loc"]), data)
    kind = error["type"]
    given = error.get("input")
    context = error.get("ctx") or {}
    if kind == "extra_forbidden":
        return loc, f"unknown key; accepted keys: {_accepted_keys(loc[:-1], data)}"
    if kind == "missing":
        return loc, f"missing required key; required keys here: {_required(loc[:-1], data)}"
    if kind in ("union_tag_invalid", "union_tag_not_found"):
        if not isinstance(given, dict):
            return loc, f"must be a mapping; got {show(given)}"
        names = list(_TAGGED[loc[0]]) if loc and loc[0] in _TAGGED else []
        return (*loc, "type"), f"must be one of {names}; got {show(given.get('type'))}"
    if kind == "greater_than":
        text = f"must be > {context['gt']:g}"
    elif kind == "greater_than_equal":
        text = f"must be >= {context['ge']:g}"
    elif kind == "less_than_equal":
        text = f"must be <= {context['le']:g}"
    elif kind in ("too_short", "too_long"):
        exact = 6 if loc[-1] == "weights" else 3 if loc[-1] in _VECTOR_KEYS or loc[-2:-1] == ("points",) else None
        if exact is not None:
            count, number = f"exactly {exact}", exact
        elif kind == "too_short":
            number = context["min_length"]  # pydantic gives every context key of its error type
            count = f"at least {number}"
        else:
            number = context["max_length"]
            count = f"at most {number}"
        text = f"must hold {count} {'entry' if number == 1 else 'entries'}"
    elif kind == "literal_error":
        text = f"must be one of [{str(context['expected']).replace(' or ', ', ')}]"
    elif kind == "value_error":
        text = str(context["error"])
        if isinstance(given, dict) or "got" in text:
            return loc, text
    elif kind in _KIND_WORDS:
        text = f"must be {_KIND_WORDS[kind]}"
    else:
        text = str(error["msg"]).replace("Input should be", "must be")
    return loc, f"{text}; got {show(given)}"


def option_owner_keys() -> set[str]:
    """Every key some controller type takes."""
    return {key for entry in CONTROLLER_TYPES.values() for key in entry.options.model_fields}


def _check_options(data: dict[str, Any], source: str) -> None:
    """Keys of `controller` that its type does not take (e.g. damping for pinv) are errors."""
    controller = data.get("controller")
    if not isinstance(controller, dict):
        return
    kind = controller.get("type", DEFAULT_CONTROLLER)
    entry = CONTROLLER_TYPES.get(kind) if isinstance(kind, str) else None
    if entry is None:
        return  # the schema reports the type
    allowed = list(entry.options.model_fields)
    known = option_owner_keys()
    for key in controller:
        if key in known and key not in allowed:
            raise TaskFileError(
                f"{source}: controller.{key}: not an option of controller type {kind!r}; its keys: {allowed}"
            )


def validate(data: dict[str, Any], source: str) -> TaskFileBase:
    """The task file's mapping checked against the schema, or TaskFileError (the first problem)."""
    _check_options(data, source)
    try:
        return task_file_model().model_validate(data)
    except ValidationError as failure:
        # an unknown key first: a misspelt required key is the cause of its "missing" error
        errors = sorted(failure.errors(), key=lambda error: error["type"] != "extra_forbidden")
        loc, text = _message(errors[0], data)
        more = f" (and {len(errors) - 1} more problem{'s' if len(errors) > 2 else ''})" if len(errors) > 1 else ""
        raise TaskFileError(f"{source}: {path_text(loc)}: {text}{more}") from None
