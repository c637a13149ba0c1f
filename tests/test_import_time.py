"""What makes importing cheap keeps its meaning (issue 18, import under 25 ms beyond numpy).

1. The integrity check of every generated module reads its header without ``hashlib`` and
   ``json`` (their imports cost ~5 ms): its SHA-256 is checked against the test vectors of
   FIPS 180-2 and against ``hashlib`` (OpenSSL) on seeded random data; its reading of the
   ``sources`` field against ``json.loads`` on seeded random fields (valid, escaped,
   malformed), value for value and error for error.
2. The verifier's own walk of the syntax tree (faster than ``ast.walk``) visits the same
   nodes in the same order as ``ast.walk`` on every generated module and on expressions of
   every other kind.
3. ``import_generated`` runs the verified tree of the generated part and the installed
   engine's code: every generated module it imports defines the same names, values and
   bytecode (file names and line numbers aside) as Python's own import of the file, and
   the same frequency response.
4. The lazy package: every ``symrail.X`` the README, the docs and the notebooks name
   resolves after a bare ``import symrail``, and ``import symrail.loader`` loads neither
   sympy nor another symrail module.
"""

import ast
import hashlib
import json
import random
import re
import shutil
import subprocess
import sys
import types
from pathlib import Path

import numpy as np
import pytest

from conftest import GENERATED, REPO, import_path


@pytest.fixture(scope="module")
def damper():
    return import_path(GENERATED / "damper.py", "symrail_import_time_damper")


# -- 1. the integrity check's own SHA-256 and JSON reading -------------------------------------
def test_the_integrity_sha256_is_sha256(damper):
    sha256 = damper._sha256()
    # FIPS 180-2, appendix B.1 and B.2 (one-block and two-block messages)
    assert sha256(b"abc").hexdigest() == (
        "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad")
    assert sha256(b"abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq").hexdigest() == (
        "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1")
    rng = random.Random(18)
    for n in (0, 1, 55, 56, 63, 64, 65, 1000, 100_000):
        data = bytes(rng.getrandbits(8) for _ in range(n))
        h = sha256()
        h.update(data[:n // 3])
        h.update(data[n // 3:])
        assert h.hexdigest() == hashlib.sha256(data).hexdigest()


def _fields(rng):
    """Seeded ``sources`` fields: what symrail writes, other JSON, and text that is not."""
    alphabet = ['a', 'b', '.', '_', ' ', '"', '\\', ',', '[', ']', '\x00', '\x1f', '\x7f',
                'é', '\u2028', '\ud800', 'n', 'u', '0', '/']
    for _ in range(3000):
        names = ["".join(rng.choice(alphabet) for _ in range(rng.randrange(0, 6)))
                 for _ in range(rng.randrange(0, 4))]
        text = json.dumps(names, ensure_ascii=rng.random() < 0.5,
                          separators=rng.choice([None, (",", ":"), (", ", ": ")]))
        yield text
        if text:                                       # and one edit of it
            k = rng.randrange(len(text))
            yield text[:k] + rng.choice(alphabet) + text[k + rng.randrange(0, 2):]
    yield from ("[]", "", "[", "]", '["]', '[""]', '["", ""]', '["a"]x', '"a"', "null",
                '{"a": 1}', '["a", 1]', "[1]", '["a" , "b"]', ' ["a"]', '["a", "b"]')


def _outcome(read, text):
    try:
        return "value", read(text)
    except ValueError as err:                          # json.JSONDecodeError is one
        return "error", type(err)


def test_the_sources_field_reads_as_json_reads_it(damper):
    fields = list(_fields(random.Random(18)))
    fast = [t for t in fields if len(t) >= 4 and t[:2] == '["' and "\\" not in t]
    assert len(fast) > 500                             # the fast path is exercised
    for text in fields:
        assert _outcome(damper._source_names, text) == _outcome(json.loads, text), text


def test_a_generated_module_imports_neither_hashlib_nor_json():
    script = ("import sys, numpy, importlib.util\n"
              "spec = importlib.util.spec_from_file_location('m', sys.argv[1])\n"
              "m = importlib.util.module_from_spec(spec)\n"
              "spec.loader.exec_module(m)\n"
              "print(' '.join(n for n in ('hashlib', 'json', '_hashlib') if n in sys.modules))")
    out = subprocess.run([sys.executable, "-c", script, str(GENERATED / "paper_vehicle.py")],
                         capture_output=True, text=True, check=True, cwd=REPO)
    assert out.stdout.strip() == "", out.stdout


# -- 2. the verifier's walk is ast's ---------------------------------------------------------
HOSTILE_EXPRESSIONS = [
    "a + b * c ** 2 - -d / e", "sqrt(x, out=y)", "f(*a, **k)", "x.y.z", "x[1:2, ...]",
    "lambda q: q", "[i for i in r if i]", "{1: 2, **m}", "(y := 3)", "f'{a!r:>{w}}'",
    "a if b else c", "not a and b or c", "a < b <= c", "await x", "yield", "b'x' @ c",
    "~a ^ b | c & d << 1 >> 2 // 3 % 4", "(1, [2], {3}, {4: 5})", "open('m', 'w').close()",
]


def _trees():
    from symrail.verify import fixed_tail
    tail = fixed_tail()
    for path in sorted(GENERATED.glob("*.py")):
        text = path.read_text(encoding="utf-8")
        yield ast.parse(text[:len(text) - len(tail)])
    for expression in HOSTILE_EXPRESSIONS:
        yield ast.parse(f"async def f():\n    _x0 = {expression}\n" if "await" in expression
                        or "yield" in expression else f"_x0 = {expression}\n")


def test_the_verifiers_walk_is_that_of_ast():
    from symrail import verify
    nodes = 0
    for tree in _trees():
        for node in ast.walk(tree):
            assert verify._children(node) == tuple(ast.iter_child_nodes(node)), ast.dump(node)
            nodes += 1
        assert list(verify._walk(tree)) == list(ast.walk(tree))
    assert nodes > 20000                               # the generated modules were read


# -- 3. import_generated runs what a plain import runs -------------------------------------
def _same_code(a, b):
    """Two code objects alike but for file names and line numbers."""
    assert (a.co_code, a.co_names, a.co_varnames, a.co_freevars, a.co_argcount,
            a.co_kwonlyargcount, a.co_flags) == (b.co_code, b.co_names, b.co_varnames,
                                                  b.co_freevars, b.co_argcount,
                                                  b.co_kwonlyargcount, b.co_flags), a.co_name
    assert len(a.co_consts) == len(b.co_consts)
    for x, y in zip(a.co_consts, b.co_consts):
        if isinstance(x, types.CodeType):
            _same_code(x, y)
        else:
            assert type(x) is type(y) and (x == y or x != x), (a.co_name, x, y)


def _same_value(a, b):
    if type(a) is not type(b):
        return False
    if isinstance(a, np.ndarray):
        return a.dtype == b.dtype and a.shape == b.shape and np.array_equal(a, b)
    if isinstance(a, (tuple, list)):
        return len(a) == len(b) and all(_same_value(x, y) for x, y in zip(a, b))
    if isinstance(a, (dict, types.MappingProxyType)):
        return list(a) == list(b) and all(_same_value(a[k], b[k]) for k in a)
    return a == b


@pytest.mark.parametrize("name", sorted(p.stem for p in GENERATED.glob("*.py")))
def test_import_generated_defines_what_a_plain_import_defines(name, tmp_path):
    import symrail.loader
    path = Path(shutil.copy(GENERATED / f"{name}.py", tmp_path / f"{name}.py"))   # unimported
    mine = symrail.loader.import_generated(path)
    plain = import_path(path, f"symrail_import_time_plain_{name}")
    assert set(vars(mine)) == set(vars(plain))
    assert mine.__doc__ == plain.__doc__ and mine.__doc__.startswith(f"{name}:")
    for key, value in vars(plain).items():
        other = getattr(mine, key)
        if isinstance(value, types.FunctionType):
            _same_code(other.__code__, value.__code__)
            assert other.__globals__ is vars(mine) and other.__defaults__ == value.__defaults__
        elif not key.startswith("__") and not isinstance(value, types.ModuleType):
            assert _same_value(other, value), key
    f = np.array([0.0, 0.7, 1.3, 9.0, 40.0])
    assert np.array_equal(mine.frf(f), plain.frf(f))


def test_the_fixed_part_alone_sets_no_docstring_and_no_future_flag():
    """Run apart from the generated part, ``_engine.py`` and ``_integrity.py`` must do
    what they do in the middle of the module's text: a docstring of their own would become
    the module's ``__doc__``, a ``from __future__`` import would change them."""
    import symrail.loader
    from symrail.verify import FIXED_FILES
    for path, code in zip(FIXED_FILES, symrail.loader._fixed_code()):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        assert ast.get_docstring(tree) is None and "__doc__" not in code.co_names
        assert not any(isinstance(s, ast.ImportFrom) and s.module == "__future__"
                       for s in tree.body)
        assert code.co_filename == str(path)


# -- 4. the lazy package keeps its public names ----------------------------------------------
def _documented_names():
    pattern = re.compile(r"\bsymrail((?:\.[A-Za-z_][A-Za-z_0-9]*)+)")
    files = [REPO / "README.md", *sorted((REPO / "docs").rglob("*.md")),
             *sorted((REPO / "notebooks").glob("*.ipynb"))]
    return sorted({m.group(1)[1:] for f in files
                   for m in pattern.finditer(f.read_text(encoding="utf-8"))})


def test_every_documented_name_resolves_after_a_bare_import():
    names = _documented_names()
    assert {"import_generated", "codegen.build", "verify", "track.known_spectra"} <= set(names)
    script = ("import functools, json, sys\nimport symrail\nbad = []\n"
              "for name in json.loads(sys.argv[1]):\n"
              "    try:\n"
              "        functools.reduce(getattr, name.split('.'), symrail)\n"
              "    except AttributeError as err:\n"
              "        bad.append(f'{name}: {err}')\n"
              "from symrail import build, load_model, generate_source, import_generated\n"
              "from symrail import track, verify, __version__\n"
              "assert import_generated is symrail.loader.import_generated\n"
              "assert build is symrail.codegen.build and track is symrail.track\n"
              "print(json.dumps(bad))")
    out = subprocess.run([sys.executable, "-c", script, json.dumps(names)], capture_output=True,
                         text=True, check=True, cwd=REPO)
    assert json.loads(out.stdout) == []


def test_importing_the_loader_loads_nothing_else_of_symrail_nor_sympy():
    script = ("import sys\nimport symrail.loader\n"
              "print(' '.join(sorted(m for m in sys.modules if m.startswith(('symrail', 'sympy'))"
              ")))")
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         check=True, cwd=REPO)
    assert out.stdout.split() == ["symrail", "symrail.loader"]
