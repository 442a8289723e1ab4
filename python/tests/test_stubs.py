"""The type stubs (geotrace/__init__.pyi, geotrace/dask.pyi, with py.typed) against the module
they describe, both ways, and the docstrings help() shows.

The stubs are read from the imported package (what the build copied or `cmake --install` put
there), parsed with ast, and executed once (annotations deferred) so that every annotation
resolves. Checked: the stub's public names are the module's (geotrace: its __all__, in order;
geotrace.dask: what it defines itself), each class's public attributes, methods and dunders
are the runtime class's own plus those an instance sets; every function and method has the
runtime's parameters (names, order, kinds, defaults and their types) and its kind (method,
classmethod, staticmethod, property, attribute); every parameter and return is annotated; the
attributes of real objects (a traced batch, exponential maps, ...) have the stubs' types, numpy
dtypes included. Docstrings: every public class, function, method and property has one that
names each of its parameters, and a docstring written in a stub is the runtime's own."""
import __future__
import ast
import inspect
import pathlib
import re
import types
import typing

import numpy as np
import pytest

import geotrace
import geotrace._expmaps
import geotrace.dask
from conftest import icosphere

PACKAGE = pathlib.Path(geotrace.__file__).parent
NO_DEFAULT = inspect.Parameter.empty
# Entries of a class's __dict__ that Python makes, not the class's author.
HOUSEKEEPING = {"__module__", "__qualname__", "__doc__", "__dict__", "__weakref__", "__annotations__",
                "__firstlineno__", "__static_attributes__"}


class Stub:
    """One .pyi file: its ast, its top-level definitions by name, and its names executed."""

    def __init__(self, name, imported=None):
        self.path = PACKAGE / name
        self.tree = ast.parse(self.path.read_text(), str(self.path))
        self.classes, self.functions, self.variables = {}, {}, {}
        self.all = None
        for node in self.tree.body:
            if isinstance(node, ast.ClassDef):
                self.classes[node.name] = node
            elif isinstance(node, ast.FunctionDef):
                self.functions[node.name] = node
            elif isinstance(node, ast.AnnAssign):
                self.variables[node.target.id] = node
            elif isinstance(node, ast.Assign) and [t.id for t in node.targets] == ["__all__"]:
                self.all = ast.literal_eval(node.value)
        self.namespace = self._execute(imported or {})

    def _execute(self, imported):
        """The stub run as Python with annotations deferred (so that classes may name later ones);
        `from . import X` takes X from `imported`, the package stub's namespace."""
        namespace = {"__name__": "stub_" + self.path.stem}
        body = []
        for node in self.tree.body:
            if isinstance(node, ast.ImportFrom) and node.level == 1 and node.module is None:
                namespace.update({a.asname or a.name: imported[a.name] for a in node.names})
            else:
                body.append(node)
        code = compile(ast.Module(body=body, type_ignores=[]), str(self.path), "exec",
                       flags=__future__.annotations.compiler_flag, dont_inherit=True)
        exec(code, namespace)
        return namespace

    def public(self):
        return {n for n in [*self.classes, *self.functions, *self.variables] if is_public(n)}


def is_public(name):
    return not name.startswith("_") or (name.startswith("__") and name.endswith("__") and name != "__all__")


@pytest.fixture(scope="module")
def stubs():
    package = Stub("__init__.pyi")
    return {"geotrace": package, "geotrace.dask": Stub("dask.pyi", package.namespace)}


@pytest.fixture(scope="module")
def samples():
    """A real object of each class, for the attributes its instances set."""
    V, F, N = icosphere(1)
    m = geotrace.Model(V, F, N)
    paths = m.trace([0, 1], 0.5, n_directions=3, tangents=True)
    maps = m.expmaps([0, 1], 0.3)
    return {"Model": m, "Paths": paths, "Path": paths[0], "ExpMaps": maps, "_SeedMaps": maps.maps,
            "GeodesicTracer": geotrace.GeodesicTracer(V, F), "InputError": geotrace.InputError("x"),
            "TopologyError": geotrace.TopologyError("x"),
            "Shards": geotrace.dask.Shards("/out", ["/out/shard-00000"], 6, 40, {"tcp://127.0.0.1:1": 1})}


# The runtime class of each stub class: the module's, or for the private _SeedMaps the type of
# ExpMaps.maps.
def runtime_class(module, name):
    return geotrace._expmaps._SeedMaps if name == "_SeedMaps" else getattr(module, name)


def stub_classes(stubs):
    return [(module, name) for module, stub in stubs.items() for name in stub.classes]


def module_of(name):
    return {"geotrace": geotrace, "geotrace.dask": geotrace.dask}[name]


# --- names ---------------------------------------------------------------------------------

def test_py_typed_and_the_stubs_are_in_the_package():
    assert (PACKAGE / "py.typed").is_file()
    assert (PACKAGE / "__init__.pyi").is_file() and (PACKAGE / "dask.pyi").is_file()


def test_the_package_stub_has_the_names_of_all_in_order(stubs):
    stub = stubs["geotrace"]
    assert stub.all == geotrace.__all__
    assert stub.public() == set(geotrace.__all__)


def dask_public_names():
    """geotrace.dask's public names: what it defines (not the modules and names it imports)."""
    names = set()
    for name, value in vars(geotrace.dask).items():
        if not is_public(name) or name.startswith("__") or isinstance(value, types.ModuleType):
            continue
        if isinstance(value, (type, types.FunctionType)) and value.__module__ != "geotrace.dask":
            continue
        names.add(name)
    return names


def test_the_dask_stub_has_the_names_dask_defines(stubs):
    assert dask_public_names() == {"INDEX", "Shards", "trace_sharded", "read_shards"}
    assert stubs["geotrace.dask"].public() == dask_public_names()


def runtime_members(cls, sample):
    """name -> kind of the class's public attributes, methods and dunders: its own and those of
    its geotrace bases (not object's or ValueError's), and what an instance sets."""
    members = {}
    for klass in reversed(cls.__mro__):
        if not klass.__module__.startswith("geotrace"):
            continue
        for name in vars(klass):
            if name not in HOUSEKEEPING and is_public(name):
                members[name] = runtime_kind(cls, name)
    for name in vars(sample):
        if is_public(name):
            members.setdefault(name, "attribute")
    return members


def runtime_kind(cls, name):
    value = inspect.getattr_static(cls, name)
    if isinstance(value, classmethod):
        return "classmethod"
    if isinstance(value, staticmethod):
        return "staticmethod"
    if isinstance(value, property):
        return "property"
    return "method" if callable(value) else "attribute"


def stub_members(node):
    members = {}
    for item in node.body:
        if isinstance(item, ast.FunctionDef):
            decorators = {d.id for d in item.decorator_list if isinstance(d, ast.Name)}
            kinds = decorators & {"classmethod", "staticmethod", "property"}
            members[item.name] = kinds.pop() if kinds else "method"
        elif isinstance(item, ast.AnnAssign):
            members[item.target.id] = "attribute"
    return {name: kind for name, kind in members.items() if is_public(name)}


def test_every_class_has_the_members_of_its_stub_and_no_others(stubs, samples):
    assert set(samples) == {name for _, name in stub_classes(stubs)}
    for module, name in stub_classes(stubs):
        cls = runtime_class(module_of(module), name)
        assert stub_members(stubs[module].classes[name]) == runtime_members(cls, samples[name]), \
            "%s.%s: stub members (left) differ from the runtime's" % (module, name)


def test_every_class_has_the_bases_of_its_stub(stubs):
    for module, name in stub_classes(stubs):
        cls = runtime_class(module_of(module), name)
        bases = [ast.unparse(b) for b in stubs[module].classes[name].bases]
        assert bases == [b.__name__ for b in cls.__bases__ if b is not object], (module, name)


# --- signatures ----------------------------------------------------------------------------

def stub_parameters(node):
    """[(name, kind, default)] of a stub function, defaults as written (they must be literals)."""
    a = node.args
    positional = a.posonlyargs + a.args
    defaults = [NO_DEFAULT] * (len(positional) - len(a.defaults)) + [literal(node, d) for d in a.defaults]
    out = [(arg.arg, inspect.Parameter.POSITIONAL_ONLY if i < len(a.posonlyargs)
            else inspect.Parameter.POSITIONAL_OR_KEYWORD, d) for i, (arg, d) in enumerate(zip(positional, defaults))]
    if a.vararg:
        out.append((a.vararg.arg, inspect.Parameter.VAR_POSITIONAL, NO_DEFAULT))
    for arg, d in zip(a.kwonlyargs, a.kw_defaults):
        out.append((arg.arg, inspect.Parameter.KEYWORD_ONLY, NO_DEFAULT if d is None else literal(node, d)))
    if a.kwarg:
        out.append((a.kwarg.arg, inspect.Parameter.VAR_KEYWORD, NO_DEFAULT))
    return out


def literal(node, default):
    value = ast.literal_eval(default)
    assert value is not Ellipsis, "%s: write the default in the stub, not ..." % node.name
    return value


def runtime_parameters(function):
    """[(name, kind, default)] of a runtime callable: inspect.signature, or for a pybind11
    callable (which has none) the signature on its docstring's first line."""
    try:
        signature = inspect.signature(function)
    except ValueError:
        return docstring_parameters(function)
    return [(p.name, p.kind, p.default) for p in signature.parameters.values()]


def docstring_parameters(function):
    """pybind11 writes "name(a: T, b: T = default) -> R" as a callable's first docstring line."""
    first = function.__doc__.splitlines()[0]
    match = re.fullmatch(r"\w+\((.*)\)( -> .*)?", first)
    assert match, "%r: no signature on the docstring's first line: %r" % (function, first)
    node = ast.parse("def f(%s): pass" % match.group(1)).body[0]
    return stub_parameters(node)


def comparable(parameters):
    return [(name, kind, default, type(default)) for name, kind, default in parameters]


def underlying(cls, name):
    value = inspect.getattr_static(cls, name)
    if isinstance(value, (classmethod, staticmethod)):
        return value.__func__
    if isinstance(value, property):
        return value.fget
    return value


def stub_functions(stubs):
    """(where, stub node, runtime callable, is a method) of every function and method in the stubs."""
    out = []
    for module, stub in stubs.items():
        for name, node in stub.functions.items():
            out.append(("%s.%s" % (module, name), node, getattr(module_of(module), name), False))
        for cname, cnode in stub.classes.items():
            cls = runtime_class(module_of(module), cname)
            for item in cnode.body:
                if isinstance(item, ast.FunctionDef):
                    out.append(("%s.%s.%s" % (module, cname, item.name), item, underlying(cls, item.name), True))
    return out


def module_hints(stub):
    """The stub's module-level annotations, resolved."""
    return {name: eval(stub.namespace["__annotations__"][name], stub.namespace) for name in stub.variables}


def test_every_function_has_the_parameters_and_defaults_of_its_stub(stubs):
    functions = stub_functions(stubs)
    assert len(functions) > 30
    for where, node, function, _ in functions:
        assert comparable(stub_parameters(node)) == comparable(runtime_parameters(function)), where


def test_the_docstring_signature_reader_reads_pybind11_callables():
    # No public callable is bound by pybind11; the reader is kept ready for one, and proved here.
    with pytest.raises(ValueError):
        inspect.signature(geotrace._geotrace.transport)
    names = [name for name, _, _ in runtime_parameters(geotrace._geotrace.transport)]
    assert names == ["start_tangent", "start_normal", "end_tangent", "end_normal", "vectors"]


def test_every_parameter_and_return_is_annotated_and_resolves(stubs):
    for where, node, _, method in stub_functions(stubs):
        a = node.args
        named = a.posonlyargs + a.args + a.kwonlyargs + [v for v in (a.vararg, a.kwarg) if v]
        unannotated = [p.arg for p in named[1 if method else 0:] if p.annotation is None]
        assert not unannotated and node.returns is not None, (where, unannotated)
    for module, stub in stubs.items():
        module_hints(stub)
        for value in stub.namespace.values():
            if isinstance(value, type) and value.__module__ == stub.namespace["__name__"]:
                typing.get_type_hints(value, stub.namespace)
                for member in vars(value).values():
                    function = member.fget if isinstance(member, property) else getattr(member, "__func__", member)
                    if isinstance(function, types.FunctionType):
                        typing.get_type_hints(function, stub.namespace)
            elif isinstance(value, types.FunctionType):
                typing.get_type_hints(value, stub.namespace)


# --- types of real values ------------------------------------------------------------------

def conforms(value, hint, namespace):
    """Whether `value` has type `hint` (a resolved stub annotation), numpy dtypes included."""
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if hint is typing.Any:
        return True
    if hint is None or hint is type(None):
        return value is None
    if origin in (typing.Union, types.UnionType):
        return any(conforms(value, a, namespace) for a in args)
    if origin is typing.Literal:
        return value in args
    if origin is np.ndarray:
        scalar = typing.get_args(args[1])[0]
        return isinstance(value, np.ndarray) and value.dtype.type is scalar
    if origin in (list, dict, tuple):
        if not isinstance(value, origin):
            return False
        if origin is list:
            return all(conforms(v, args[0], namespace) for v in value)
        if origin is dict:
            return all(conforms(k, args[0], namespace) and conforms(v, args[1], namespace) for k, v in value.items())
        return len(value) == len(args) and all(conforms(v, a, namespace) for v, a in zip(value, args))
    if hint is float:
        return isinstance(value, (float, int)) and not isinstance(value, (bool, np.generic))
    if hint is int:
        return isinstance(value, int) and not isinstance(value, bool)
    if isinstance(hint, type) and namespace.get(hint.__name__) is hint and hint.__module__.startswith("stub_"):
        return type(value).__name__ == hint.__name__  # a class of the stub: the runtime class of its name
    return isinstance(value, hint)


def test_the_attributes_of_real_objects_have_the_stubs_types(stubs, samples):
    checked = 0
    for module, name in stub_classes(stubs):
        namespace = stubs[module].namespace
        hints = typing.get_type_hints(namespace[name], namespace)
        for attribute, hint in hints.items():
            value = getattr(samples[name], attribute)
            assert conforms(value, hint, namespace), "%s.%s: %r is not %s" % (name, attribute, value, hint)
            checked += 1
        for member, kind in stub_members(stubs[module].classes[name]).items():
            if kind == "property":
                hint = typing.get_type_hints(namespace[name].__dict__[member].fget, namespace)["return"]
                assert conforms(getattr(samples[name], member), hint, namespace), (name, member)
                checked += 1
    assert checked > 50
    for module, stub in stubs.items():
        hints = module_hints(stub)
        for variable in stub.variables:
            if is_public(variable):
                assert conforms(getattr(module_of(module), variable), hints[variable], stub.namespace), variable


def test_a_traced_continuation_has_the_stubs_types(stubs, samples):
    """The end state: a batch continued from the ends of another (pairs=True) and its Path."""
    paths = samples["Paths"]
    more = samples["Model"].trace((paths.end_surface_face, paths.end_surface_bary), paths.lengths,
                                  directions=paths.end_tangent, pairs=True)
    namespace = stubs["geotrace"].namespace
    for obj, name in ((more, "Paths"), (more[len(more) - 1], "Path")):
        for attribute, hint in typing.get_type_hints(namespace[name], namespace).items():
            assert conforms(getattr(obj, attribute), hint, namespace), (name, attribute)


# --- docstrings ----------------------------------------------------------------------------

def documented(stubs):
    """(where, docstring, parameter names) of every public class and of its public functions,
    methods and properties; __init__'s parameters are the class docstring's to name."""
    out = []
    for module, stub in stubs.items():
        runtime = module_of(module)
        for name in stub.functions:
            function = getattr(runtime, name)
            out.append(("%s.%s" % (module, name), function.__doc__, parameter_names(function)))
        for cname in stub.classes:
            if not is_public(cname):
                continue
            cls = runtime_class(runtime, cname)
            init = cls.__dict__.get("__init__")
            out.append(("%s.%s" % (module, cname), cls.__dict__.get("__doc__"),
                        parameter_names(init) if init else []))
            for member, kind in stub_members(stub.classes[cname]).items():
                if kind != "attribute" and not member.startswith("__"):
                    function = underlying(cls, member)
                    out.append(("%s.%s.%s" % (module, cname, member), function.__doc__, parameter_names(function)))
    return out


def parameter_names(function):
    names = [name for name, _, _ in runtime_parameters(function)]
    return [n for n in names if n not in ("self", "cls")]


def test_every_public_class_and_function_has_a_docstring_naming_its_parameters(stubs):
    entries = documented(stubs)
    assert len(entries) > 25
    for where, doc, names in entries:
        assert doc and doc.strip(), "%s: no docstring" % where
        missing = [n for n in names if not re.search(r"\b%s\b" % re.escape(n), doc, re.IGNORECASE)]
        assert not missing, "%s: the docstring does not name %s" % (where, ", ".join(missing))


def test_a_docstring_in_a_stub_is_the_runtimes_own(stubs):
    compared = 0
    for module, stub in stubs.items():
        for cname, node in stub.classes.items():
            text = ast.get_docstring(node)
            if text is not None:
                cls = runtime_class(module_of(module), cname)
                assert inspect.cleandoc(cls.__doc__) == text, "%s.%s" % (module, cname)
                compared += 1
    assert compared >= 2  # InputError and TopologyError, whose docstrings an editor finds only here
