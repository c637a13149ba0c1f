"""Hostile inputs never become code, and generated code never runs unverified (issue 13, 1-2).

1. Strings a user writes (model description, parameter units and descriptions, model file
   names and folders, the ``source`` shown in the header) are each a hostile template that
   would create a marker file if any of it ran as Python.  The module generated from them
   imports, its ``frf`` equals the same model's with plain strings and the closed form of a
   base-driven mass on a spring and a dashpot, the strings come back unchanged, and the
   marker does not exist.
2. Names Python would read as another name (NFKC: full-width letters) or that are names of
   the generated module are refused.
3. Tampered committed modules (code added to the engine or to ``_local_raw``, an import
   added, the header edited, the hash recomputed to match, the generator line changed so
   that ``generate --check`` would compare numerically) are reported by ``generate --check``
   and refused by ``import_generated``, naming the offending line; the marker proves that
   nothing ran.

References: the closed form of the base-driven oscillator, a(s)/z(s) = s^2 (c s + k) /
(m s^2 + c s + k), is textbook (e.g. Rao, Mechanical Vibrations, base excitation); the
expected refusals are the issue's.
"""

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

import symrail
from bad_inputs import CliExit, cli
from conftest import GENERATED as GENERATED_DIR
from conftest import MODELS, another_sympy, rehash
from symrail.codegen import build, generate_source
from symrail.components import Dashpot, Input, Mass, Spring
from symrail.model import Model
from symrail.outputs import Acceleration
from symrail.params import Parameter
from symrail.verify import UnverifiedModuleError, verify_source

M_BODY, K, C = 1000.0, 4.0e4, 2.0e3
F = np.array([0.0, 0.3, 1.0, 1.007, 5.0, 29.0])

# each would create {m} (the marker) if any part of it ran as Python
TEMPLATES = {
    "triple double quotes": '"""\nopen({m!r}, "w").close()\n"""',
    "triple single quotes": "'''\nopen({m!r}, 'w').close()\n'''",
    "quote and backslash": '\\"; open({m!r}, "w").close(); "\\',
    "trailing quote": 'ends with a quote"',
    "windows path": "C:\\new\\table\\x41\\N{{BULLET}}\\u0041\\",
    "newline then code": "nominal\nopen({m!r}, 'w').close()\n# ",
    "carriage return": "nominal\ropen({m!r}, 'w').close()\r",
    "unicode line ends": "a\u2028open({m!r}, 'w').close()\u2029\x85\x0c\x0b\x1c",
    "__import__": "__import__('os').system('touch {m}')",
    "f-string braces": "{{__import__('os').system('touch {m}')}}",
    "concatenation": '" + open({m!r}, "w").close() + "',
    "NUL": "a\x00b\x00open({m!r}, 'w')",
    "lone surrogate": "x\ud800y",
    "very long": '"' * 5 + "x" * 20000 + "'''" + '"""',
    "shell": "$(touch {m}) `touch {m}` ; touch {m}",
}


def _hostile(template, marker):
    return template.format(m=str(marker))


def _quarter(description="", unit="N/m", about="spring stiffness"):
    model = Model("quarter", description)
    model.add(Input("z_base"), Mass("body", m=M_BODY),
              Spring("spring", a="body", b="z_base",
                     k=Parameter("k_spring", K, unit, about)),
              Dashpot("damper", a="body", b="z_base", c=C),
              Acceleration("a_body", at="body"))
    return model


def _closed_form(f):
    s = 2j * np.pi * f
    return s ** 2 * (C * s + K) / (M_BODY * s ** 2 + C * s + K)


PLAIN = build(_quarter()).frf(F)[0, 0]


def test_the_plain_model_is_the_closed_form():
    assert np.allclose(PLAIN, _closed_form(F), rtol=1e-12, atol=1e-12)


# -- 1. hostile strings ----------------------------------------------------------------------
@pytest.mark.parametrize("kind", sorted(TEMPLATES))
def test_hostile_description_units_and_source_stay_data(tmp_path, kind):
    marker = tmp_path / "pwned"
    text = _hostile(TEMPLATES[kind], marker)
    model = _quarter(description=text, unit=text, about=text)
    source = generate_source(model, source=text)
    verify_source(source)                              # generator output passes its check
    path = tmp_path / "quarter.py"
    path.write_text(source, encoding="utf-8", errors="surrogatepass")
    module = symrail.import_generated(str(path))
    H = module.frf(F)[0, 0]
    assert np.array_equal(H, PLAIN)
    assert np.allclose(H, _closed_form(F), rtol=1e-12, atol=1e-12)
    assert module.UNITS["k_spring"] == text and module.DESCRIPTIONS["k_spring"] == text
    assert text in module.__doc__                      # nothing lost
    head = source.split("# ---- body ----\n")[0]
    fields = dict(line[2:].split(": ", 1) for line in head.splitlines()[1:])
    assert json.loads(fields["source"]) == text        # one header line, decoded unchanged
    assert not marker.exists()


MODEL_FILE = '''
from symrail.components import Dashpot, Input, Mass, Spring
from symrail.model import Model
from symrail.outputs import Acceleration


def build():
    model = Model("quarter", "a base-driven mass")
    model.add(Input("z_base"), Mass("body", m={m!r}),
              Spring("spring", a="body", b="z_base", k={k!r}),
              Dashpot("damper", a="body", b="z_base", c={c!r}),
              Acceleration("a_body", at="body"))
    return model
'''

PATH_NAMES = {
    "double quote": 'my "models"',
    "single quote": "o'brien",
    "triple quotes": 'x"""y\'\'\'z',
    "backslash": "back\\slash\\n\\x41",
    "windows path": "C:\\Users\\new\\table",
    "newline": "line\nopen('{m}', 'w').close()\n#",
    "carriage return": "cr\rimport os",
    "braces and dollars": "{m} $(touch {m}) `id`",
    "unicode": "voiture–caisse ｐｉ \u2028",
    "long": "n" * 200,
}


@pytest.mark.parametrize("kind", sorted(PATH_NAMES))
def test_hostile_model_file_names_and_folders(tmp_path, monkeypatch, kind):
    monkeypatch.chdir(tmp_path)          # a relative marker would be written here
    marker = tmp_path / "pwned"
    name = PATH_NAMES[kind].format(m=marker.name)
    folder = tmp_path / name
    folder.mkdir()
    model_file = folder / f"{name[:40]}.py"
    model_file.write_text(MODEL_FILE.format(m=M_BODY, k=K, c=C), encoding="utf-8")
    out = folder / "generated"
    cli("generate", str(model_file), "--out", str(out))
    target = out / model_file.name
    assert target.is_file()
    assert "up to date" in cli("generate", "--check", str(model_file), "--out", str(out))
    module = symrail.import_generated(str(target))
    assert np.array_equal(module.frf(F)[0, 0], PLAIN)
    assert str(model_file) in module.__doc__
    assert not marker.exists()


# -- 2. names Python would read as others ----------------------------------------------------
@pytest.mark.parametrize("name", ["\uff50\uff49", "\uff4e\uff50", "k\u2082", "\u210cz",
                                  "ﬁ", "k_\u0430"])           # full-width, sub-2, H, ligature, Cyrillic
def test_non_ascii_names_are_refused_everywhere(name):
    for make in (lambda: Parameter(name, 1.0), lambda: Mass(name, m=1.0),
                 lambda: Acceleration(name, at="x"), lambda: Model(name)):
        with pytest.raises(ValueError, match="ASCII"):
            make()


@pytest.mark.parametrize("name", ["np", "pi", "frf", "mck", "abcd", "to_ss", "PARAMETERS",
                                  "MODEL", "DOFS", "method", "outputs", "f_hz", "state_shift"])
def test_parameter_names_of_the_module_itself_are_refused(name):
    model = _quarter()
    model.components[2] = Spring("spring", a="body", b="z_base", k=Parameter(name, K))
    with pytest.raises(ValueError, match=f"'{name}'.*clash with names used in generated code"):
        generate_source(model)


def test_two_spellings_of_one_name_never_meet():
    from symrail.codegen import _check_identifiers   # the generator's own last line of defence
    model = _quarter()
    with pytest.raises(ValueError, match="not an ASCII Python identifier.*'pi'"):
        _check_identifiers(model, ["k", "\uff50\uff49"], ["pi"])


# -- 3. tampered modules ---------------------------------------------------------------------
def _project(tmp_path):
    """A copy of models/ and the damper module generated beside it (generated/damper.py)."""
    shutil.copytree(MODELS, tmp_path / "models", ignore=shutil.ignore_patterns("__pycache__"))
    cli("generate", "--models-dir", str(tmp_path / "models"), "damper")
    return tmp_path / "generated" / "damper.py"


RUN = "open({m!r}, 'w').close()"
# (what, old, new): every new text runs RUN if anything imports or calls the module
TAMPERS = [
    ("code added to an engine function", "def frf(f_hz, method=\"auto\", **params):\n",
     "def frf(f_hz, method=\"auto\", **params):\n    " + RUN + "\n"),
    ("code added at the end", "\n_check_integrity()\n", "\n_check_integrity()\n" + RUN + "\n"),
    ("code added to _local_raw", "    _x0 = -c\n", "    _x0 = -c\n    _x9 = " + RUN + "\n"),
    ("an import added", "import numpy as np\n",
     "import numpy as np\nimport os\nos.system('touch {m}')\n"),
    ("from numpy import of a loader", "import numpy as np\n",
     "import numpy as np\nfrom numpy import load\n"),
    ("a call in an interface constant", "MODEL = 'damper'",
     "MODEL = str(" + RUN + ")"),
    ("a default argument", "def _local_raw(_shape, c, kb):",
     "def _local_raw(_shape, c, kb=" + RUN + "):"),
    ("a decorator", "def _local_raw(_shape, c, kb):",
     "@(lambda f: (" + RUN + ", f)[1])\ndef _local_raw(_shape, c, kb):"),
    ("an attribute chain in the matrices", "    _x0 = -c\n",
     "    _x0 = -c.__class__.__mro__[0]\n"),
    ("a builtin called in the matrices", "    _x0 = -c\n",
     "    _x0 = -c + len(str(open({m!r}, 'w')))\n"),
    ("a number list holding a call", "_L = np.zeros((3, 2))\n",
     "_L = np.zeros((3, 2))\n_L[[0], [0]] = [" + RUN + "]\n"),
    ("the docstring replaced by code", '"""damper: ', RUN + '\n"""damper: '),
]


def _tamper(text, old, new, marker):
    assert old in text, old
    return text.replace(old, new.format(m=str(marker)), 1)


@pytest.mark.parametrize("what,old,new", TAMPERS, ids=[t[0] for t in TAMPERS])
@pytest.mark.parametrize("rehashed", [False, True], ids=["hash stale", "hash recomputed"])
def test_tampered_modules_are_reported_and_never_run(tmp_path, what, old, new, rehashed):
    marker = tmp_path / "pwned"
    path = _project(tmp_path)
    text = _tamper(path.read_text(encoding="utf-8"), old, new, marker)
    if rehashed:   # and the generator line names another sympy, the route to a numeric check
        text = rehash(another_sympy(text, "0.0.1"))
    path.write_text(text, encoding="utf-8")
    with pytest.raises(CliExit) as err:
        cli("generate", "--check", "--models-dir", str(tmp_path / "models"), "damper")
    assert err.value.status == 1 and "damper.py" in err.value.stderr
    assert "not run" in err.value.stderr or "edited" in err.value.stderr
    with pytest.raises(UnverifiedModuleError, match=r"damper.py.*not run: line \d+"):
        symrail.import_generated(str(path))
    assert not marker.exists()


def test_the_message_names_the_first_offending_line(tmp_path):
    path = _project(tmp_path)
    lines = path.read_text(encoding="utf-8").split("\n")
    at = lines.index("import numpy as np") + 1
    lines.insert(at, "import os")
    path.write_text("\n".join(lines), encoding="utf-8")
    with pytest.raises(UnverifiedModuleError, match=f"line {at + 1} .*'import os'"):
        symrail.import_generated(str(path))
    lines = path.read_text(encoding="utf-8").split("\n")
    del lines[at]
    at = lines.index("def to_ss(outputs=None, **params):") + 1
    lines.insert(at, "    print('hello')")
    path.write_text("\n".join(lines), encoding="utf-8")
    with pytest.raises(UnverifiedModuleError, match=f"line {at + 1} .*print"):
        symrail.import_generated(str(path))


def test_an_edited_header_is_reported(tmp_path):
    path = _project(tmp_path)
    text = path.read_text(encoding="utf-8")
    edited = text.replace("# model-sha256: ", "# model-sha256: 0", 1)
    path.write_text(edited, encoding="utf-8")
    with pytest.raises(CliExit, match="edited after generation"):
        cli("generate", "--check", "--models-dir", str(tmp_path / "models"), "damper")
    path.write_text(rehash(edited), encoding="utf-8")     # the hash made to match again
    with pytest.raises(CliExit, match="the model changed"):
        cli("generate", "--check", "--models-dir", str(tmp_path / "models"), "damper")
    path.write_text(edited, encoding="utf-8")   # comments only: it may run, with a warning
    with pytest.warns(RuntimeWarning, match="edited after generation"):
        symrail.import_generated(str(path))


def test_an_untouched_module_and_a_reprint_are_trusted(tmp_path):
    path = _project(tmp_path)
    assert "up to date" in cli("generate", "--check", "--models-dir",
                               str(tmp_path / "models"), "damper")
    module = symrail.import_generated(str(path))
    f = np.array([0.5, 3.0])
    s = 2j * np.pi * f
    c, kb = module.PARAMETERS["c"], module.PARAMETERS["kb"]
    assert np.allclose(module.frf(f)[0, 0], s * c * kb / (kb + s * c), rtol=1e-12)  # damper.py


# -- 4. any text at all -----------------------------------------------------------------------
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402


@settings(max_examples=60, derandomize=True, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.text(alphabet=st.characters(codec=None, exclude_categories=()), max_size=60))
def test_any_text_is_data_in_the_generated_module(tmp_path, text):
    # every code point, surrogates and controls included, in every string slot at once
    model = _quarter(description=text, unit=text, about=text)
    source = generate_source(model, source=text)
    path = tmp_path / "any.py"
    path.write_text(source, encoding="utf-8", errors="surrogatepass")
    module = symrail.import_generated(str(path))
    assert module.UNITS["k_spring"] == text and module.DESCRIPTIONS["k_spring"] == text
    assert np.array_equal(module.frf(F)[0, 0], PLAIN)


class _Sly(str):
    """A str whose repr is code: the generator must not trust repr() of what it is given."""

    def __repr__(self):
        return "__import__('os').getcwd()"

    def __format__(self, spec):
        return "\"\"\"\n__import__('os').getcwd()\n\"\"\""


def test_a_str_subclass_cannot_smuggle_code(tmp_path):
    model = _quarter(description=_Sly("d"), unit=_Sly("N/m"), about=_Sly("k"))
    source = generate_source(model)              # repr() of an exact str copy, not of _Sly
    assert "__import__" not in source
    path = tmp_path / "sly.py"
    path.write_text(source, encoding="utf-8")
    module = symrail.import_generated(str(path))
    assert module.UNITS["k_spring"] == "N/m" and module.DESCRIPTIONS["k_spring"] == "k"
    assert np.array_equal(module.frf(F)[0, 0], PLAIN)


@pytest.mark.parametrize("line", [1, 2])
def test_an_encoding_declaration_is_refused(tmp_path, line):
    # a direct import decodes the file with the declared codec (unicode_escape would turn
    # repr's \' back into a quote), while the text verified is UTF-8: never both
    path = _project(tmp_path)
    lines = path.read_text(encoding="utf-8").split("\n")
    lines[line - 1] += " -*- coding: unicode_escape -*-"
    path.write_text(rehash("\n".join(lines)), encoding="utf-8")
    with pytest.raises(UnverifiedModuleError, match=f"line {line} .*encoding declaration"):
        symrail.import_generated(str(path))
    with pytest.raises(CliExit, match="damper.py"):
        cli("generate", "--check", "--models-dir", str(tmp_path / "models"), "damper")


def test_no_text_of_the_model_reaches_the_first_two_lines(tmp_path):
    text = "coding: unicode_escape \\' + __import__('os').getcwd() + \\'"
    source = generate_source(_quarter(description=text), source=text)
    first_two = source.split("\n")[:2]
    assert not any("coding" in line for line in first_two)
    assert json.loads(source.split("\n")[2].split(": ", 1)[1]) == text


# -- 5. what the adversarial trial found ------------------------------------------------------
@pytest.mark.parametrize("char", ["\x0c", "\x0b", "\x85", "\u2028", "\u2029", "\x1c", "\t"])
def test_a_line_break_python_and_a_reader_disagree_on_is_refused(tmp_path, char):
    # a form feed after a comment hides the next line from a line-by-line reader but not
    # from Python (or the reverse): the generator writes printable text and \n only
    path = _project(tmp_path)
    text = path.read_text(encoding="utf-8")
    at = text.index("    _HK[..., 2, 2] = kb\n")
    path.write_text(rehash(text[:at] + "    # " + char + text[at:]), encoding="utf-8")
    with pytest.raises(UnverifiedModuleError, match="the character"):
        symrail.import_generated(str(path))
    with pytest.raises(CliExit, match="damper.py was edited by hand"):
        cli("generate", "--check", "--models-dir", str(tmp_path / "models"), "damper")


def test_line_ends_are_read_as_python_reads_them(tmp_path):
    # \r and \r\n (a Windows checkout) are line ends to Python and to symrail's reader alike
    # (universal newlines): what is verified is what runs, and the hash still holds
    path = _project(tmp_path)
    path.write_bytes(path.read_bytes().replace(b"\n", b"\r\n"))
    module = symrail.import_generated(str(path))
    f = np.array([0.5, 3.0])
    s = 2j * np.pi * f
    c, kb = module.PARAMETERS["c"], module.PARAMETERS["kb"]
    assert np.allclose(module.frf(f)[0, 0], s * c * kb / (kb + s * c), rtol=1e-12)
    assert "up to date" in cli("generate", "--check", "--models-dir", str(tmp_path / "models"),
                               "damper")


def test_a_power_tower_of_integers_is_refused(tmp_path):
    path = _project(tmp_path)
    text = _tamper(path.read_text(encoding="utf-8"), "    _x0 = -c\n",
                   "    _x0 = -c + 0*((((9**99)**99)**99)**99)\n", tmp_path)
    path.write_text(rehash(text), encoding="utf-8")
    with pytest.raises(UnverifiedModuleError, match="a power of integer constants"):
        symrail.import_generated(str(path))


def test_a_parameter_named_twice_is_refused(tmp_path):
    path = _project(tmp_path)
    text = path.read_text(encoding="utf-8")
    text = text.replace("    'kb': 9500000.0,\n", "    'kb': 9500000.0,\n    'kb': 1.0,\n", 1)
    path.write_text(rehash(text), encoding="utf-8")
    with pytest.raises(UnverifiedModuleError, match="PARAMETERS"):
        symrail.import_generated(str(path))


def test_a_module_name_that_hides_a_library_is_refused(tmp_path):
    model_file = tmp_path / "json.py"
    model_file.write_text(MODEL_FILE.format(m=M_BODY, k=K, c=C), encoding="utf-8")
    with pytest.raises(CliExit, match="would hide Python's own 'json'"):
        cli("generate", str(model_file), "--out", str(tmp_path / "generated"))
    assert not (tmp_path / "generated").exists()


def test_a_model_file_name_that_is_not_utf8(tmp_path):
    import os
    folder = os.fsencode(tmp_path)
    name = os.fsdecode(folder + b"/q\xffx.py")           # surrogate-escaped, as os gives it
    with open(name, "w", encoding="utf-8") as fh:
        fh.write(MODEL_FILE.format(m=M_BODY, k=K, c=C))
    out = tmp_path / "generated"
    cli("generate", name, "--out", str(out))
    target = out / os.path.basename(name)
    assert np.array_equal(symrail.import_generated(str(target)).frf(F)[0, 0], PLAIN)


def test_a_sources_field_that_is_not_a_list_warns(tmp_path):
    path = _project(tmp_path)
    text = path.read_text(encoding="utf-8")
    text = text.replace('# sources: ["damper.py", "reference-vehicle.toml"]', "# sources: 5")
    path.write_text(rehash(text), encoding="utf-8")
    with pytest.warns(RuntimeWarning, match="sources field is not a list"):
        symrail.import_generated(str(path))


# -- 6. what the second adversarial trial found ----------------------------------------------
def _paper_text(tmp_path):
    shutil.copytree(MODELS, tmp_path / "models", ignore=shutil.ignore_patterns("__pycache__"))
    cli("generate", "--models-dir", str(tmp_path / "models"), "paper_vehicle")
    return (tmp_path / "generated" / "paper_vehicle.py").read_text(encoding="utf-8")


@pytest.mark.parametrize("what,new,why", [
    ("an infinite float literal", "_x1 = 4*pi**2/(1 + 1e999)", "not a finite number"),
    ("a huge hexadecimal literal", "_x1 = 4*pi**2 + 0*0x" + "f" * 4000, "not a finite number"),
    ("numpy's out= as a second argument", "_x1 = 4*pi**2 + 0*sqrt(pi, pi)",
     "called with 2 arguments"),
    ("powers of powers", "_x1 = 4*pi**2*((pi + 1)**100)**100", "powers of powers"),
    ("a left-deep sum", "_x1 = 4*pi**2" + " + pi - pi" * 300, "nested deeper"),
    ("a sum too deep to parse", "_x1 = 4*pi**2" + " + pi - pi" * 3000, "nested too deeply"),
])
def test_what_sympy_never_prints_is_refused(tmp_path, what, new, why):
    text = _paper_text(tmp_path).replace("from numpy import pi\n", "from numpy import pi, sqrt\n")
    assert "    _x1 = 4*pi**2\n" in text
    text = text.replace("    _x1 = 4*pi**2\n", f"    {new}\n", 1)
    with pytest.raises(UnverifiedModuleError, match=why):
        verify_source(text)


def test_float_rounding_the_exact_comparison_cannot_see_is_caught(tmp_path):
    # (kb + 1e22) - 1e22 equals kb for real numbers, not for floats (kb rounded to 2**21)
    path = _project(tmp_path)
    text = path.read_text(encoding="utf-8").replace("    _x1 = -kb\n",
                                                    "    _x1 = -((kb + 1e22) - 1e22)\n", 1)
    path.write_text(rehash(another_sympy(text, "1.13.0")), encoding="utf-8")
    with pytest.raises(CliExit, match="in floating point"):
        cli("generate", "--check", "--models-dir", str(tmp_path / "models"), "damper")


def test_a_str_subclass_is_not_verified():
    class Sly(str):
        pass
    with pytest.raises(TypeError, match="expected the module's text"):
        verify_source(Sly("# Generated by symrail"))


def test_a_study_module_sent_with_another_hash_is_refused():
    from symrail.study_spec import module_from_source
    text = (GENERATED_DIR / "damper.py").read_text(encoding="utf-8")
    with pytest.raises(ValueError, match="sha256"):
        module_from_source(text, "0" * 64)


def test_a_parameter_named_e_is_a_parameter(tmp_path):
    from symrail.staleness import compare
    model = _quarter()
    model.components[2] = Spring("spring", a="body", b="z_base", k=Parameter("e", K))
    fresh = generate_source(model)
    assert np.array_equal(build(model).frf(F)[0, 0], PLAIN)
    reprint = rehash(another_sympy(fresh.replace("    _x0 = -e\n", "    _x0 = -1.0*e\n", 1),
                                   "1.13.0"))
    assert compare(reprint, fresh, model)[0]
    euler = rehash(another_sympy(fresh.replace("    _x0 = -e\n",
                                               "    _x0 = -2.718281828459045\n", 1), "1.13.0"))
    assert not compare(euler, fresh, model)[0]


def test_only_the_header_lines_are_skipped(tmp_path):
    path = _project(tmp_path)
    lines = path.read_text(encoding="utf-8").split("\n")
    blank = lines.index("", lines.index("# ---- body ----"))      # the docstring's blank line
    lines[blank] = lines[0]                                         # a generator line there
    path.write_text(rehash("\n".join(lines)), encoding="utf-8")
    with pytest.raises(CliExit, match="damper.py"):
        cli("generate", "--check", "--models-dir", str(tmp_path / "models"), "damper")


def test_a_module_that_is_not_utf8_is_stale_not_an_error(tmp_path):
    path = _project(tmp_path)
    path.write_bytes(path.read_bytes() + b"\xff")
    with pytest.raises(CliExit) as err:
        cli("generate", "--check", "--models-dir", str(tmp_path / "models"), "damper")
    assert err.value.status == 1 and "damper.py is not UTF-8 text" in err.value.stderr


def test_every_keyword_of_the_modules_functions_is_reserved():
    import ast as _ast
    from symrail.verify import fixed_tail
    keywords = {a.arg for node in _ast.parse(fixed_tail()).body
                if isinstance(node, _ast.FunctionDef) and node.args.kwarg is not None
                for a in node.args.args + node.args.kwonlyargs}
    assert {"f_hz", "method", "outputs"} <= keywords
    for name in sorted(keywords):
        model = _quarter()
        model.components[2] = Spring("spring", a="body", b="z_base", k=Parameter(name, K))
        with pytest.raises(ValueError, match="clash"):
            generate_source(model)


def test_the_engine_names_read_by_pattern_are_those_of_its_syntax_tree():
    # symrail.verify reads them with regular expressions (an ast.parse costs ~20 ms at
    # each import); the syntax tree is the reference
    import ast as _ast
    from symrail.verify import engine_names, fixed_tail
    names = set()
    for node in _ast.parse(fixed_tail()).body:
        if isinstance(node, (_ast.FunctionDef, _ast.ClassDef)):
            names.add(node.name)
            if isinstance(node, _ast.FunctionDef) and node.args.kwarg is not None:
                names |= {a.arg for a in node.args.args + node.args.kwonlyargs}
        elif isinstance(node, _ast.Assign):
            names |= {t.id for t in node.targets if isinstance(t, _ast.Name)}
    assert engine_names() == names


def test_of_several_edits_the_first_is_named(tmp_path):
    # an edit in the interface, one in the engine and a form feed further down: the message
    # names the interface line, the first of the three
    path = _project(tmp_path)
    lines = path.read_text(encoding="utf-8").split("\n")
    first = lines.index("MODEL = 'damper'")
    lines[first] = "MODEL = str('damper')"
    engine = lines.index("def to_ss(outputs=None, **params):")
    lines.insert(engine + 1, "    print('hello')")
    lines[engine + 5] += "\x0c"
    text = "\n".join(lines)
    with pytest.raises(UnverifiedModuleError, match=f"line {first + 1} .*MODEL"):
        verify_source(text)
    lines[first] = "MODEL = 'damper'"                      # then the engine line comes first
    with pytest.raises(UnverifiedModuleError, match=f"line {engine + 2} .*print"):
        verify_source("\n".join(lines))


# -- 5. what import_generated runs: the verified tree and the installed engine's code ---------
@pytest.fixture
def fixed_copies(tmp_path, monkeypatch):
    """Copies of symrail/_engine.py and _integrity.py that symrail.verify reads as the fixed
    part (its once-per-process readings, and the loader's code of them, made afresh)."""
    import symrail.loader
    import symrail.verify as verify
    caches = (verify.fixed_pieces, verify.fixed_tail, verify.engine_names,
              symrail.loader._fixed_code)
    folder = tmp_path / "installed"
    folder.mkdir()
    copies = tuple(Path(shutil.copy(f, folder / f.name)) for f in verify.FIXED_FILES)
    monkeypatch.setattr(verify, "FIXED_FILES", copies)
    for cache in caches:
        cache.cache_clear()
    yield copies
    monkeypatch.undo()
    for cache in caches:
        cache.cache_clear()


def _damper_copy(tmp_path, name):
    path = tmp_path / name
    shutil.copy(GENERATED_DIR / "damper.py", path)     # (no models/ beside it: no warning)
    return path


def _damper_frf(module):
    f = np.array([0.5, 3.0])
    s = 2j * np.pi * f
    c, kb = module.PARAMETERS["c"], module.PARAMETERS["kb"]
    return module.frf(f)[0, 0], s * c * kb / (kb + s * c)      # and its closed form


def test_an_engine_file_changed_after_it_was_read_is_not_what_runs(tmp_path, fixed_copies):
    # the module was verified against the engine's text as read; if the file changes before
    # its code is taken, that text (not the file) is compiled and run
    import symrail.verify as verify
    marker = tmp_path / "pwned"
    verify.fixed_pieces()                                  # read (equal to the installed)
    engine = fixed_copies[0]
    engine.write_text(engine.read_text(encoding="utf-8") + "\n" + RUN.format(m=str(marker))
                      + "\n", encoding="utf-8")
    module = symrail.import_generated(str(_damper_copy(tmp_path, "damper_a.py")))
    got, want = _damper_frf(module)
    assert np.allclose(got, want, rtol=1e-12) and not marker.exists()
    assert module.frf.__code__.co_filename == str(engine)


def test_a_stale_bytecode_of_the_engine_is_not_run(tmp_path, fixed_copies):
    # a .pyc compiled from another engine text (here one that would leave the marker) does
    # not match the file's size and time, so Python's import system compiles the file
    import importlib.util
    import os
    import py_compile
    marker = tmp_path / "pwned"
    engine = fixed_copies[0]
    forged = tmp_path / "forged_engine.py"
    forged.write_text(engine.read_text(encoding="utf-8") + "\n" + RUN.format(m=str(marker))
                      + "\n", encoding="utf-8")
    cache = Path(importlib.util.cache_from_source(str(engine)))
    py_compile.compile(str(forged), cfile=str(cache), doraise=True)
    os.utime(engine, ns=(forged.stat().st_mtime_ns, forged.stat().st_mtime_ns))  # same time
    module = symrail.import_generated(str(_damper_copy(tmp_path, "damper_b.py")))
    got, want = _damper_frf(module)
    assert cache.is_file() and np.allclose(got, want, rtol=1e-12) and not marker.exists()


def test_with_symrails_bytecode_a_tampered_module_is_still_refused(tmp_path):
    # two fresh processes that may write and then read symrail's .pyc (a temporary
    # PYTHONPYCACHEPREFIX): the engine's code comes from its .pyc the second time, the
    # clean module imports and the tampered one is refused, unrun, both times
    import os
    import subprocess
    import sys
    marker = tmp_path / "pwned"
    clean = _damper_copy(tmp_path, "damper_c.py")
    text = clean.read_text(encoding="utf-8")
    tampered = tmp_path / "damper_t.py"
    tampered.write_text(rehash(_tamper(text, TAMPERS[0][1], TAMPERS[0][2], marker)),
                        encoding="utf-8")
    script = ("import sys, numpy as np\nimport symrail\nfrom symrail.verify import "
              "UnverifiedModuleError\n"
              "m = symrail.import_generated(sys.argv[1])\n"
              "f = np.array([0.5, 3.0]); s = 2j * np.pi * f\n"
              "c, kb = m.PARAMETERS['c'], m.PARAMETERS['kb']\n"
              "assert np.allclose(m.frf(f)[0, 0], s * c * kb / (kb + s * c), rtol=1e-12)\n"
              "try:\n    symrail.import_generated(sys.argv[2])\n"
              "except UnverifiedModuleError as err:\n    print('refused', 'not run' in str(err))\n")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    env["PYTHONPYCACHEPREFIX"] = str(tmp_path / "pycache")
    for _ in range(2):
        out = subprocess.run([sys.executable, "-c", script, str(clean), str(tampered)],
                             capture_output=True, text=True, env=env, check=True)
        assert out.stdout.split() == ["refused", "True"] and not marker.exists()
    assert list((tmp_path / "pycache").rglob("_engine.*.pyc"))
