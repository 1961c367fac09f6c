"""Writes the .pyi stubs of the native module, monolss._monolss, from the signatures pybind11 puts in
its docstrings (monolss/_signatures.py reads them). Run by the build after the module links:

    python3 make_stubs.py PYTHON_DIR     (PYTHON_DIR holds the monolss package)

It writes PYTHON_DIR/monolss/_monolss/__init__.pyi and one .pyi per submodule. (mypy's stubgen in
Debian 12 reads no keyword-only marker in pybind11's signatures and turns those functions into
(*args, **kwargs); nor does it map pybind11's type names, such as numpy.ndarray[numpy.uint8].)
"""
import glob
import importlib.util
import inspect
import os
import re
import sys

HEADER = '''# Generated from the pybind11 signatures of monolss._monolss by apps/python/make_stubs.py: do not edit.
import os
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy
import numpy.typing
'''

# pybind11's type names -> annotations.
TYPE_NAMES = [
    (r"\bmonolss\._monolss\.(\w+)", r"\1"),
    (r"\bnumpy\.ndarray\[(numpy\.\w+)\]", r"numpy.typing.NDArray[\1]"),
    (r"\bnumpy\.ndarray\b(?!\[)", "numpy.typing.NDArray[Any]"),
    (r"\b(int|float)\[\d+\]", r"\1"),  # std::array<int, 3>: a list of 3
    (r"\bobject\b", "Any"),
    (r"\bsequence\b", "Sequence[Any]"),
    (r"\bdict\b(?!\[)", "Dict[str, Any]"),
    (r"\btuple\b(?!\[)", "Tuple[Any, ...]"),
    (r"\blist\b(?!\[)", "List[Any]"),
]


def annotation(type_name, parameter=False):
    """parameter: pybind11 takes any sequence for a list and any mapping for a dict."""
    for pattern, replacement in TYPE_NAMES:
        type_name = re.sub(pattern, replacement, type_name)
    if parameter:
        type_name = re.sub(r"\bList\[", "Sequence[", re.sub(r"\bDict\[", "Mapping[", type_name))
    return type_name


def docstring(text, indent):
    if not text:
        return ""
    text = text.replace("\\", "\\\\").replace('"""', '\\"\\"\\"')
    return f'{indent}"""{text}"""\n'


def native_of(value):
    """A pybind11 method of a class is an instancemethod; the function is its __func__."""
    return getattr(value, "__func__", value)


def function_stub(name, value, indent, signatures, method):
    """The stub of a function or method, from its pybind11 signature."""
    native = native_of(value)
    parsed = signatures.parse(native.__doc__, native.__name__)
    if parsed is None:
        sys.exit(f"make_stubs: {name} has no pybind11 signature (an overload?)")
    params, star_seen = [], False
    for i, p in enumerate(parsed.params):
        if method and i == 0:
            params.append("self")
            continue
        if p.kind == inspect.Parameter.KEYWORD_ONLY and not star_seen:
            params.append("*")
            star_seen = True
        if p.kind == inspect.Parameter.VAR_KEYWORD:
            params.append(f"**{p.name}: Any")
        else:
            type_name = annotation(p.type, parameter=True)
            if p.name in signatures.PATH_PARAMS and type_name in ("str", "Optional[str]"):
                type_name = type_name.replace("str", "Union[str, os.PathLike[str]]")
            params.append(f"{p.name}: {type_name}" + (" = ..." if p.default is not None else ""))
    head = f"{indent}def {name}({', '.join(params)}) -> {annotation(parsed.returns)}:"
    if parsed.doc:
        return head + "\n" + docstring(parsed.doc, indent + "    ") + f"{indent}    ...\n"
    return head + " ...\n"


def class_stub(cls, signatures):
    bases = ", ".join(b.__name__ for b in cls.__bases__ if b.__name__ not in ("object", "pybind11_object"))
    lines = [f"class {cls.__name__}{f'({bases})' if bases else ''}:\n", docstring(inspect.getdoc(cls), "    ")]
    for name, value in sorted(vars(cls).items()):
        if name.startswith("_") and name != "__init__":
            continue
        if isinstance(value, property):
            parsed = signatures.parse(f"f{value.fget.__doc__.splitlines()[0]}", "f")
            lines.append(f"    @property\n    def {name}(self) -> {annotation(parsed.returns)}: ...\n")
        elif callable(value) and (name != "__init__" or native_of(value).__doc__.startswith("__init__(")):
            lines.append(function_stub(name, value, "    ", signatures, method=True))
    if len(lines) == 2 and not lines[1]:
        lines.append("    ...\n")
    return "".join(lines)


def module_stub(module, signatures, folder):
    parts = [HEADER]
    submodules = []
    for name, value in sorted(vars(module).items()):
        if name.startswith("_"):
            continue
        if inspect.ismodule(value):
            submodules.append(name)
            module_stub(value, signatures, os.path.join(folder, name))
        elif inspect.isclass(value):
            parts.append("\n\n" + class_stub(value, signatures))
        elif callable(value):
            parts.append("\n\n" + function_stub(name, value, "", signatures, method=False))
    for name in submodules:
        parts.insert(1, f"from . import {name} as {name}\n")
    path = os.path.join(folder, "__init__.pyi") if submodules else folder + ".pyi"
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path + ".tmp", "w") as f:
        f.write("".join(parts))
    os.replace(path + ".tmp", path)


def load(name, path):
    """A module from its file alone: not through the package, whose import needs numpy."""
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def main():
    package = os.path.join(os.path.abspath(sys.argv[1]), "monolss")
    native = glob.glob(os.path.join(package, "_monolss.*.so"))
    if len(native) != 1:
        sys.exit(f"make_stubs: expected one _monolss module in {package}, found {native}")
    module = load("monolss._monolss", native[0])
    signatures = load("_signatures", os.path.join(package, "_signatures.py"))
    module_stub(module, signatures, os.path.join(package, "_monolss"))


if __name__ == "__main__":
    main()
