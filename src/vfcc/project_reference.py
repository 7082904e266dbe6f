"""The project-file reference, generated from the schema (the docs page ``reference/project-file.md``).

Every section and key of a project file comes from the pydantic models of :mod:`vfcc.project`
(:class:`~vfcc.project.ProjectFile` and the models of its fields, walked recursively), so a section
added there appears here without an edit. An *open* section (``[design]``, ``[options]``, the site keys
of ``[[wind]]``) takes its free keys from the library dataclass named in
:data:`vfcc.project.OPEN_SECTIONS`; an open section missing from that map is an error (the docs build
fails), never a silently empty table.

For each key the reference gives

- **type** and **default** (TOML spelling) from the annotation;
- **unit**: the first ``[...]`` of the key's description (the numpydoc convention of vfcc);
- **valid**: the pydantic constraints (``gt``, ``ge``, ``lt``, ``le``, the ``Literal`` choices) or, for a
  dataclass field, what its ``__post_init__`` check answers when probed with out-of-range values
  (the ``valid`` of the :class:`~vfcc.errors.InvalidInputError` it raises; "—" when nothing is checked);
- **description**: the key's ``Field(description=...)``, else its attribute docstring (the string under
  it: :func:`attribute_docstrings`, read from the source here, not by pydantic at import), or its entry in
  the numpydoc ``Parameters``/``Attributes`` section of the dataclass.
"""

from __future__ import annotations

import ast
import dataclasses
import functools
import inspect
import itertools
import re
import textwrap
import types
import typing
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any, Literal, get_args, get_origin

import annotated_types
from pydantic import BaseModel
from pydantic_core import PydanticUndefined

from vfcc.errors import InvalidInputError

__all__ = ["Key", "Section", "attribute_docstrings", "project_sections", "reference_markdown"]

_UNIT = re.compile(r"\[([^\[\]]+)\]")
_HEADER = re.compile(r"^`\[+[\w.]+\]+`:?\s*")  # a docstring's leading "`[section]`:"
_PROBES: tuple[Any, ...] = (-1.0e30, 0.0, 0.5, 1.0e30)


@dataclass(frozen=True)
class Key:
    """One key of a section: TOML name, type, default, unit, valid range and description (all text)."""

    name: str
    type: str
    default: str
    unit: str
    valid: str
    description: str


@dataclass(frozen=True)
class Section:
    """One section of the project file: its TOML header, a summary and its keys."""

    header: str
    summary: str
    keys: tuple[Key, ...]


# ----------------------------------------------------------------------------------------- formatting
def _strip(annotation: Any) -> Any:
    """``Annotated[X, ...]`` → X."""
    while get_origin(annotation) is typing.Annotated:
        annotation = get_args(annotation)[0]
    return annotation


def _members(annotation: Any) -> tuple[Any, ...]:
    """The members of a union (``X | None`` → (X, None)); a non-union is its own only member."""
    annotation = _strip(annotation)
    if get_origin(annotation) in (typing.Union, types.UnionType):
        return tuple(_strip(a) for a in get_args(annotation))
    return (annotation,)


def _type_name(annotation: Any) -> str:
    """TOML-flavoured name of a type annotation (``list of float``, ``"a" | "b"`` as ``string``…)."""
    names = [_one_type(a) for a in _members(annotation) if a is not type(None)]
    return " or ".join(dict.fromkeys(names))


def _one_type(a: Any) -> str:
    origin = get_origin(a)
    if origin is Literal:
        kinds = {type(v) for v in get_args(a)}
        return "string" if kinds == {str} else " or ".join(sorted(k.__name__ for k in kinds))
    if origin in (list, tuple) or a in (list, tuple):
        args = [x for x in get_args(a) if x is not Ellipsis]
        if origin is tuple and len(args) > 1 and Ellipsis not in get_args(a):
            return "[" + ", ".join(_type_name(x) for x in args) + "]"
        return "list of " + (_type_name(args[0]) if args else "values")
    if origin is dict or a is dict:
        return "table"
    if isinstance(a, type) and issubclass(a, BaseModel):
        return "table"
    return {float: "float", int: "integer", str: "string", bool: "boolean"}.get(a, getattr(a, "__name__", str(a)))


def _toml(value: Any) -> str:
    """A default value as it is written in TOML ("not set" for None)."""
    if value is None:
        return "not set"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k} = {_toml(v)}" for k, v in value.items()) + "}"
    if isinstance(value, BaseModel):
        return "{}" if not value.model_dump(exclude_defaults=True) else str(value.model_dump(exclude_defaults=True))
    return str(value)


def _unit(description: str, type_name: str) -> str:
    """The unit of a key: the first ``[...]`` of its description (none for a table)."""
    match = _UNIT.search(description)
    return match.group(1) if match and "table" not in type_name else ""


def _capital(text: str) -> str:
    return text[:1].upper() + text[1:]


def _markdown(text: str) -> str:
    """RST inline markup of the docstrings as Markdown (````x```` → ```x```, ``:func:`x``` → ```x```)."""
    return re.sub(r"(?::\w+:)?`+([^`]+?)`+", lambda m: f"`{m.group(1).lstrip('~')}`", text)


def _choices(annotation: Any) -> list[str]:
    out = []
    for a in _members(annotation):
        if get_origin(a) is Literal:
            out += [_toml(v) for v in get_args(a)]
    return out


def _first_paragraph(doc: str | None) -> str:
    text = (doc or "").strip().split("\n\n")[0]
    return _markdown(" ".join(line.strip() for line in text.splitlines()))


# ------------------------------------------------------------------------------------- pydantic keys
_BOUNDS = ((annotated_types.Gt, "gt", ">"), (annotated_types.Ge, "ge", "≥"), (annotated_types.Lt, "lt", "<"),
           (annotated_types.Le, "le", "≤"))  # fmt: skip


def _pydantic_valid(info: Any) -> str:
    parts = []
    for meta in info.metadata:
        for kind, attr, sign in _BOUNDS:
            if isinstance(meta, kind):
                parts.append(f"{sign} {_toml(getattr(meta, attr))}")
    choices = _choices(info.annotation)
    if choices:
        parts.append(" | ".join(choices) if not parts else "or " + " | ".join(choices))
    return ", ".join(parts) if parts else "—"


def _pydantic_default(info: Any) -> str:
    if info.default_factory is not None:
        return _toml(info.default_factory())
    if info.default is PydanticUndefined:
        return "required"
    return _toml(info.default)


@functools.cache
def _class_docstrings(cls: type) -> dict[str, str]:
    """``{attribute: docstring}`` of the annotated attributes of ``cls``'s own body (its source, parsed)."""
    try:
        source = inspect.getsource(cls)
    except (OSError, TypeError):  # no source (built in, or defined interactively)
        return {}
    tree = ast.parse(textwrap.dedent(source))
    body = next((n.body for n in ast.walk(tree) if isinstance(n, ast.ClassDef) and n.name == cls.__name__), [])
    docs = {}
    for stmt, following in itertools.pairwise(body):
        if (isinstance(stmt, ast.AnnAssign) and isinstance(stmt.target, ast.Name) and isinstance(following, ast.Expr)
                and isinstance(following.value, ast.Constant) and isinstance(following.value.value, str)):  # fmt: skip
            docs[stmt.target.id] = inspect.cleandoc(following.value.value)
    return docs


def attribute_docstrings(model: type[BaseModel]) -> dict[str, str]:
    """The description of each field of ``model``: its ``Field(description=...)``, else the string under it.

    This is what pydantic's ``use_attribute_docstrings`` gives, read here on demand: that option
    finds each class's source at import by scanning every loaded module's path (≈ 0.3–0.6 s of the
    CLI's start-up), for descriptions that only this reference reads. As there, the docstring of a
    field is the one in the body of the class that declares (annotates) it.
    """
    out = {}
    for name, info in model.model_fields.items():
        owner = next((c for c in model.__mro__ if name in vars(c).get("__annotations__", {})), model)
        out[name] = info.description if info.description is not None else _class_docstrings(owner).get(name, "")
    return out


def _model_keys(model: type[BaseModel]) -> list[Key]:
    keys = []
    docs = attribute_docstrings(model)
    for name, info in model.model_fields.items():
        description, type_name = _first_paragraph(docs[name]), _type_name(info.annotation)
        keys.append(Key(name=info.alias or name, type=type_name, default=_pydantic_default(info),
                        unit=_unit(description, type_name), valid=_pydantic_valid(info),
                        description=description))  # fmt: skip
    return keys


# ------------------------------------------------------------------------------------ dataclass keys
def _numpydoc_entries(doc: str | None) -> dict[str, str]:
    """``name, name2:`` entries of the numpydoc ``Parameters``/``Attributes`` sections of ``doc``."""
    lines = (doc or "").expandtabs().splitlines()
    entries: dict[str, str] = {}
    current: list[str] = []
    base = -1  # indentation of the section being read (-1: not in such a section)
    for i, line in enumerate(lines):
        stripped, indent = line.strip(), len(line) - len(line.lstrip())
        if i + 1 < len(lines) and stripped and set(lines[i + 1].strip()) == {"-"}:
            base, current = (indent if stripped in ("Parameters", "Attributes") else -1), []
        elif base < 0 or not stripped or set(stripped) == {"-"}:
            continue
        elif indent == base:
            current = [n.strip() for n in stripped.split(" : ")[0].rstrip(":").split(",")]
            entries.update({n: "" for n in current})
        elif indent > base:
            entries.update({n: f"{entries[n]} {stripped}".strip() for n in current})
    return entries


def _probe(cls: type, name: str, annotation: Any) -> str:
    """What ``cls``'s own check says is valid for field ``name`` (probing out-of-range values)."""
    kinds = _members(annotation)
    if any(get_origin(a) is tuple for a in kinds):
        probes: tuple[Any, ...] = tuple((p,) for p in _PROBES)
    elif any(a in (float, int) for a in kinds):
        probes = _PROBES
    else:
        return "—"
    found: list[str] = []
    for value in probes:
        try:
            cls(**{name: value})
        except InvalidInputError as exc:
            if exc.field == name or exc.field.startswith(f"{name}["):
                found.append(str(exc.valid))
        except (TypeError, ValueError, ArithmeticError):
            continue
    return "; ".join(dict.fromkeys(found)) if found else "—"


def _dataclass_keys(cls: type) -> list[Key]:
    docs = _numpydoc_entries(cls.__doc__)
    hints = typing.get_type_hints(cls)
    keys = []
    for f in dataclasses.fields(cls):
        if not f.init:
            continue
        default = f.default if f.default is not dataclasses.MISSING else (
            f.default_factory() if f.default_factory is not dataclasses.MISSING else PydanticUndefined)  # fmt: skip
        description, type_name = _markdown(docs.get(f.name, "")), _type_name(hints[f.name])
        choices = _choices(hints[f.name])
        valid = " | ".join(choices) if choices else _probe(cls, f.name, hints[f.name])
        keys.append(Key(name=f.name, type=type_name,
                        default="required" if default is PydanticUndefined else _toml(default),
                        unit=_unit(description, type_name), valid=valid, description=description))  # fmt: skip
    return keys


# -------------------------------------------------------------------------------------------- walking
def _submodel(annotation: Any) -> tuple[type[BaseModel] | None, bool]:
    """The model class of a field (``Model``, ``Model | None`` or ``list[Model]``) and whether it is a list."""
    for a in _members(annotation):
        if get_origin(a) is list and get_args(a):
            inner = _strip(get_args(a)[0])
            if isinstance(inner, type) and issubclass(inner, BaseModel):
                return inner, True
        if isinstance(a, type) and issubclass(a, BaseModel):
            return a, False
    return None, False


def _sections(model: type[BaseModel], header: str, open_sections: dict[str, type],
              summary: str) -> Iterator[Section]:  # fmt: skip
    keys = _model_keys(model)
    section_name = header.strip("[]")
    if model.model_config.get("extra") == "allow":
        cls = open_sections.get(section_name)
        if cls is None:
            raise KeyError(f"open section {header} has no dataclass in vfcc.project.OPEN_SECTIONS")
        keys += [k for k in _dataclass_keys(cls) if k.name not in {x.name for x in keys}]
        summary = f"{summary} Its keys are the fields of `{cls.__module__}.{cls.__qualname__}`.".strip()
    yield Section(header=header, summary=summary, keys=tuple(keys))
    docs = attribute_docstrings(model)
    for name, info in model.model_fields.items():
        sub, is_list = _submodel(info.annotation)
        if sub is None:
            continue
        path = f"{header.strip('[]')}.{name}" if header else name
        child = f"[[{path}]]" if is_list else f"[{path}]"
        specific = "__doc__" in vars(sub) and sub.model_config.get("extra") != "allow"
        own = _capital(_HEADER.sub("", _first_paragraph(sub.__doc__))) if specific else ""
        summary = " ".join(x for x in (_first_paragraph(docs[name]), own) if x)
        yield from _sections(sub, child, open_sections, summary)


def project_sections(model: type[BaseModel] | None = None, open_sections: dict[str, type] | None = None
                     ) -> list[Section]:  # fmt: skip
    """Every section of the project file (top-level keys first), generated from the schema.

    Parameters
    ----------
    model:
        The root model (default :class:`vfcc.project.ProjectFile`).
    open_sections:
        Dotted section path → dataclass of an open section (default :data:`vfcc.project.OPEN_SECTIONS`).

    Raises
    ------
    KeyError
        An open section (``extra = "allow"``) has no dataclass in ``open_sections``.
    """
    from vfcc.project import OPEN_SECTIONS, ProjectFile

    root = ProjectFile if model is None else model
    mapping = dict(OPEN_SECTIONS if open_sections is None else open_sections)
    return list(_sections(root, "", mapping, "Top-level keys of the file."))


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ") or "—"


def reference_markdown(sections: list[Section] | None = None) -> str:
    """The project-file reference page as Markdown (one table per section; default :func:`project_sections`)."""
    out = [
        "# Project-file reference",
        "",
        "Generated from the schema (`vfcc.project`) when the documentation is built: every section and key",
        "that `vfcc run` accepts, with its type, default, unit and valid range. An unknown key is an error; a",
        "missing key takes its default. Values are SI units. Keys marked *required* have no default. Ranges of",
        'open sections are what the library\'s own check answers (probed); "—" means the value is not checked.',
        "Start from `vfcc init FILE --example office12` ([Your own building](../your-building.md)).",
        "",
    ]
    for section in project_sections() if sections is None else sections:
        title = section.header or "Top level"
        out += [f"## `{title}`" if section.header else f"## {title}", "", section.summary, "",
                "| key | type | default | unit | valid | description |", "|---|---|---|---|---|---|"]  # fmt: skip
        for k in section.keys:
            default = f"*{k.default}*" if k.default in ("required", "not set") else f"`{k.default}`"
            cells = [f"`{k.name}`", k.type, default,
                     k.unit, k.valid, k.description]  # fmt: skip
            out.append("| " + " | ".join(_cell(c) for c in cells) + " |")
        out.append("")
    return "\n".join(out)


if __name__ == "__main__":  # pragma: no cover - ``python -m vfcc.project_reference > page.md``
    print(reference_markdown())
