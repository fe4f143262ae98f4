"""Config dataclasses whose fields carry docstrings and declared valid ranges, and the
command-line flags generated from them.

A field declares its range where it is defined, just above its docstring::

    critic_lr: float = bounded(1e-3, gt=0)
    \"\"\"critic Adam learning rate (paper Table I)\"\"\"

``add_config_args`` turns each field into a typed ``--flag`` that rejects values outside the
range (a one-line usage error, before any file is written); ``check_ranges`` applies the same
ranges to a config built in Python. A ``None`` default ("per skill") is always allowed.
"""

from __future__ import annotations

import argparse
import ast
import dataclasses
import inspect
import math
import textwrap
from dataclasses import dataclass
from typing import Any

from benchmark.core.errors import BadInput


@dataclass(frozen=True)
class Range:
    """Where a field's values may lie: bounds (inclusive ``ge``/``le``, exclusive ``gt``/``lt``)
    or a set of choices. Numbers must also be finite."""

    ge: float | None = None
    gt: float | None = None
    le: float | None = None
    lt: float | None = None
    choices: tuple[Any, ...] | None = None

    def problem(self, value: Any) -> str | None:
        """Why ``value`` is outside the range, or None."""
        if self.choices is not None:
            ok = value in self.choices
            return (
                None if ok else f"must be one of {', '.join(map(str, self.choices))}, got {value!r}"
            )
        if isinstance(value, bool) or not isinstance(value, int | float):
            return f"must be a number, got {value!r}"
        if not math.isfinite(value):
            return f"must be finite, got {value}"
        inside = (
            (self.ge is None or value >= self.ge)
            and (self.gt is None or value > self.gt)
            and (self.le is None or value <= self.le)
            and (self.lt is None or value < self.lt)
        )
        return None if inside else f"must be {self.text()}, got {value}"

    def text(self) -> str:
        if self.choices is not None:
            return "one of " + ", ".join(map(str, self.choices))
        bounds = [(">=", self.ge), (">", self.gt), ("<=", self.le), ("<", self.lt)]
        return " and ".join(f"{op} {b:g}" for op, b in bounds if b is not None) or "finite"


def bounded(
    default: Any,
    *,
    ge: float | None = None,
    gt: float | None = None,
    le: float | None = None,
    lt: float | None = None,
    choices: tuple[Any, ...] | None = None,
) -> Any:
    """A dataclass field with its default and its valid range."""
    valid = Range(ge=ge, gt=gt, le=le, lt=lt, choices=choices)
    return dataclasses.field(default=default, metadata={"range": valid})


def field_range(f: dataclasses.Field) -> Range | None:
    return f.metadata.get("range")


def check_ranges(config: Any, keyword: str | None = None) -> None:
    """BadInput naming the first field of a config outside its declared range: as its
    command-line flag (``--field-name``), or, for a config handed in Python as the argument
    ``keyword``, as ``keyword.field_name`` (what the caller wrote)."""
    for f in dataclasses.fields(config):
        valid, value = field_range(f), getattr(config, f.name)
        if valid is not None and value is not None:
            problem = valid.problem(value)
            if problem:
                name = f"--{f.name.replace('_', '-')}" if keyword is None else f"{keyword}.{f.name}"
                raise BadInput(f"{name} {problem}")


def field_docs(cls: type) -> dict[str, str]:
    """The docstring written under each field of a dataclass, by field name; a subclass's
    docstring for a field it redefines replaces its base class's."""
    docs: dict[str, str] = {}
    for klass in reversed(cls.__mro__):
        if dataclasses.is_dataclass(klass):
            docs.update(_own_field_docs(klass))
    return docs


def _own_field_docs(cls: type) -> dict[str, str]:
    tree = ast.parse(textwrap.dedent(inspect.getsource(cls)))
    body = tree.body[0].body
    docs = {}
    for node, after in zip(body, body[1:], strict=False):
        if (
            isinstance(node, ast.AnnAssign)
            and isinstance(node.target, ast.Name)
            and isinstance(after, ast.Expr)
            and isinstance(after.value, ast.Constant)
            and isinstance(after.value.value, str)
        ):
            docs[node.target.id] = " ".join(after.value.value.split())
    return docs


_TRUE, _FALSE = ("true", "yes", "1", "on"), ("false", "no", "0", "off")


def _parse_bool(text: str) -> bool:
    if text.lower() in _TRUE:
        return True
    if text.lower() in _FALSE:
        return False
    raise argparse.ArgumentTypeError(f"must be true or false, got {text!r}")


_KINDS = {"int": int, "float": float, "str": str, "bool": _parse_bool}


def _flag_type(base: Any, valid: Range | None, flag: str):
    def parse(text: str) -> Any:
        try:
            value = base(text)
        except ValueError:
            kind = getattr(base, "__name__", "value")
            raise argparse.ArgumentTypeError(f"must be {kind}, got {text!r}") from None
        problem = valid.problem(value) if valid is not None else None
        if problem:
            raise argparse.ArgumentTypeError(problem)
        return value

    parse.__name__ = getattr(base, "__name__", "value")
    return parse


def add_config_args(parser: argparse.ArgumentParser, cls: type, skip: tuple[str, ...] = ()) -> None:
    """One ``--flag`` per field, typed, ranged and documented from the dataclass."""
    docs = field_docs(cls)
    for f in dataclasses.fields(cls):
        if f.name in skip:
            continue
        kind = str(f.type).removesuffix(" | None")
        if kind not in _KINDS:
            raise TypeError(f"{cls.__name__}.{f.name}: no flag for type {f.type}")
        valid = field_range(f)
        flag = "--" + f.name.replace("_", "-")
        shown = "per skill" if f.default is None else f.default
        limits = f"; valid: {valid.text()}" if valid is not None else ""
        parser.add_argument(
            flag,
            type=_flag_type(_KINDS[kind], valid, flag),
            default=argparse.SUPPRESS,  # absent unless given: the dataclass holds the default
            help=f"{docs.get(f.name, '')} (default: {shown}{limits})".replace("%", "%%"),
        )


def config_overrides(args: argparse.Namespace, cls: type) -> dict[str, Any]:
    """The fields the user gave on the command line."""
    return {
        f.name: getattr(args, f.name)
        for f in dataclasses.fields(cls)
        if getattr(args, f.name, None) is not None
    }


@dataclass(frozen=True)
class Searched:
    """One config field's search range for tuning (``benchmark.protocol.tuning``): a set of
    ``choices``, or a ``low``-``high`` interval, on a log scale if ``log``. A family declares
    its search space beside its config, as a ``{field: Searched}`` mapping."""

    choices: tuple[Any, ...] | None = None
    low: float | None = None
    high: float | None = None
    log: bool = False

    def __post_init__(self) -> None:
        if (self.choices is None) == (self.low is None or self.high is None):
            raise ValueError("a searched field has choices, or low and high")
