"""The signatures pybind11 writes at the head of each native docstring, read back.

pybind11 functions have no inspect.signature, and a wrong argument type gets pybind11's list of
"incompatible function arguments". wrap() gives a native function or method a Python one that has
the signature, raises a TypeError that names the argument with the wrong type, and words the
errors of options the way Python callers name them (``batch``, not the command's ``--batch``).
make_stubs.py writes the .pyi stubs from the same parse.
"""
from __future__ import annotations

import functools
import inspect
import os
import re
from typing import Any, Callable, List, NamedTuple, Optional, TypeVar

F = TypeVar("F", bound=Callable[..., Any])

# The parameters that name files or folders: they take os.PathLike too.
PATH_PARAMS = {"weights", "out", "gt_dir", "det_dir", "kitti_root", "split", "image", "images", "video", "calib",
               "camera", "viz", "work_dir", "path", "dir", "out_dir", "sidecar_dir", "image_sizes"}


class Param(NamedTuple):
    name: str
    type: str  # as pybind11 writes it: str, List[str], Optional[Tuple[int, int]], numpy.ndarray[numpy.uint8]
    default: Optional[str]  # its repr, or None
    kind: inspect._ParameterKind


class Parsed(NamedTuple):
    params: List[Param]
    returns: str
    doc: str  # the docstring after the signature


def split_top_level(text: str, separator: str = ",") -> List[str]:
    """Splits at separators outside brackets and quotes."""
    parts, depth, quote, start = [], 0, "", 0
    for i, c in enumerate(text):
        if quote:
            quote = "" if c == quote and text[i - 1] != "\\" else quote
        elif c in "'\"":
            quote = c
        elif c in "([{<":
            depth += 1
        elif c in ")]}>":
            depth -= 1
        elif c == separator and depth == 0:
            parts.append(text[start:i].strip())
            start = i + 1
    if text[start:].strip():
        parts.append(text[start:].strip())
    return parts


def parse(doc: Optional[str], name: str) -> Optional[Parsed]:
    """The signature at the head of a pybind11 docstring; None for an overloaded function or none."""
    first, _, rest = (doc or "").partition("\n")
    match = re.fullmatch(re.escape(name) + r"\((.*)\) -> (.+)", first.strip())
    if not match:
        return None
    params, kind = [], inspect.Parameter.POSITIONAL_OR_KEYWORD
    for part in split_top_level(match.group(1)):
        if part == "*":
            kind = inspect.Parameter.KEYWORD_ONLY
        elif part.startswith("**"):
            params.append(Param(part[2:].split(":")[0], "Any", None, inspect.Parameter.VAR_KEYWORD))
        elif part.startswith("*"):
            params.append(Param(part[1:].split(":")[0], "Any", None, inspect.Parameter.VAR_POSITIONAL))
            kind = inspect.Parameter.KEYWORD_ONLY
        else:
            declaration, _, default = part.partition(" = ")
            param_name, _, param_type = declaration.partition(": ")
            params.append(Param(param_name, param_type or "object", default or None, kind))
    return Parsed(params, match.group(2), rest.strip())


class _Shown:
    """A type or a default as pybind11 shows it, for inspect.signature (which would quote a str)."""

    def __init__(self, text: str) -> None:
        self.text = text

    def __repr__(self) -> str:
        return self.text


def signature(parsed: Parsed) -> inspect.Signature:
    return inspect.Signature(
        [inspect.Parameter(p.name, p.kind, annotation=_Shown(p.type),
                           default=inspect.Parameter.empty if p.default is None else _Shown(p.default))
         for p in parsed.params],
        return_annotation=_Shown(parsed.returns))


def matches(type_name: str, value: Any) -> bool:
    """Whether pybind11 could take value for type_name (generously: it names the culprit only)."""
    optional = re.fullmatch(r"Optional\[(.*)\]", type_name)
    if optional:
        return value is None or matches(optional.group(1), value)
    if type_name == "str":
        return isinstance(value, str)
    if type_name == "bool":
        return isinstance(value, bool) or type(value).__name__ == "bool_"
    if type_name == "int":
        return isinstance(value, int) or hasattr(value, "__index__")
    if type_name == "float":
        return isinstance(value, (int, float)) or hasattr(value, "__float__")
    element = re.fullmatch(r"(?:List|Sequence)\[(.*)\]", type_name)
    if element or type_name in ("sequence", "list"):
        if isinstance(value, (str, bytes)) or not hasattr(value, "__iter__"):
            return False
        return not element or all(matches(element.group(1), v) for v in value)
    pair = re.fullmatch(r"Tuple\[(.*)\]", type_name)
    if pair:
        types = split_top_level(pair.group(1))
        return (isinstance(value, (tuple, list)) and len(value) == len(types)
                and all(matches(t, v) for t, v in zip(types, value)))
    if type_name == "dict":
        return hasattr(value, "keys")
    return True  # object, arrays, our classes: pybind11's own checks say more


def _article(type_name: str) -> str:
    return {"str": "a str", "int": "an int", "float": "a number", "bool": "True or False",
            "List[str]": "a list of str", "sequence": "a sequence"}.get(type_name, type_name)


def type_error(name: str, parsed: Parsed, bound: inspect.BoundArguments) -> TypeError:
    for param in parsed.params:
        if param.name in bound.arguments and param.kind not in (inspect.Parameter.VAR_KEYWORD,
                                                                 inspect.Parameter.VAR_POSITIONAL):
            value = bound.arguments[param.name]
            if not matches(param.type, value):
                shown = repr(value)
                shown = shown if len(shown) <= 60 else shown[:57] + "..."
                return TypeError(f"{name}(): {param.name} must be {_article(param.type)}, not "
                                 f"{type(value).__name__} ({shown})")
    return TypeError(f"{name}(): the arguments' types do not match {name}{signature(parsed)}")


def python_keywords(message: str, keywords: List[str]) -> str:
    """The pipelines name the command's options (--max-frames); a Python caller passed keywords."""
    def keyword(match: "re.Match[str]") -> str:
        name = match.group(1).replace("-", "_")
        return name if name in keywords else match.group(0)
    return re.sub(r"--([a-z][a-z0-9-]*)", keyword, message)


def wrap(native: F, name: Optional[str] = None) -> F:
    """native (a pybind11 function or method) behind a Python function with its signature."""
    parsed = parse(native.__doc__, native.__name__)
    if parsed is None:
        return native
    shown_name = name or native.__name__
    python_signature = signature(parsed)
    options = [p.name for p in parsed.params]
    path_params = [p.name for p in parsed.params if p.name in PATH_PARAMS and p.type in ("str", "Optional[str]")]

    @functools.wraps(native)
    def call(*args: Any, **kwargs: Any) -> Any:
        try:
            bound = python_signature.bind(*args, **kwargs)
        except TypeError as e:
            raise TypeError(f"{shown_name}(): {e}") from None
        for param in path_params:  # paths may be os.PathLike, as everywhere in Python
            if isinstance(bound.arguments.get(param), os.PathLike):
                bound.arguments[param] = os.fspath(bound.arguments[param])
        try:
            return native(*bound.args, **bound.kwargs)
        except TypeError as e:
            if "incompatible function arguments" not in str(e) and "incompatible constructor" not in str(e):
                raise
            raise type_error(shown_name, parsed, bound) from None
        except ValueError as e:  # monolss.Error
            message = python_keywords(str(e), options)
            if message == str(e):
                raise
            raise type(e)(message) from None

    call.__signature__ = python_signature  # type: ignore[attr-defined]
    call.__doc__ = parsed.doc
    return call  # type: ignore[return-value]


def wrap_class(cls: type) -> None:
    """Every pybind11 method of cls (the constructor too) behind wrap()."""
    for attribute, value in list(vars(cls).items()):
        if type(value).__name__ == "instancemethod" and (attribute == "__init__" or not attribute.startswith("_")):
            setattr(cls, attribute, wrap(value.__func__, f"{cls.__name__}.{attribute}"
                                         if attribute != "__init__" else cls.__name__))


def wrap_module(module: Any, prefix: str = "") -> None:
    """The module's functions and classes behind wrap(), in place (prefix: a submodule's name and a dot)."""
    for attribute, value in list(vars(module).items()):
        if attribute.startswith("_"):
            continue
        if type(value).__name__ == "builtin_function_or_method":
            setattr(module, attribute, wrap(value, prefix + attribute))
        elif type(value).__name__ == "pybind11_type":
            wrap_class(value)
        elif inspect.ismodule(value):
            wrap_module(value, prefix + attribute + ".")
