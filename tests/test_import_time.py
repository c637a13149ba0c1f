"""What makes importing cheap keeps its meaning (issue 18, import under 25 ms beyond numpy).

1. The integrity check of every generated module reads its header without ``hashlib`` and
   ``json`` (their imports cost ~5 ms): its SHA-256 is checked against the test vectors of
   FIPS 180-2 and against ``hashlib`` (OpenSSL) on seeded random data; its reading of the
   ``sources`` field against ``json.loads`` on seeded random fields (valid, escaped,
   malformed), value for value and error for error.
"""

import hashlib
import json
import random
import subprocess
import sys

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
