def _sha256():
    """SHA-256 without hashlib's import, which loads OpenSSL (~3-4 ms of every import):
    CPython's own implementation (``_sha2``; ``_sha256`` before 3.12), else hashlib's."""
    try:
        from _sha2 import sha256
    except ImportError:
        try:
            from _sha256 import sha256
        except ImportError:
            from hashlib import sha256
    return sha256


def _source_names(field):
    """``json.loads(field)`` of the header's ``sources`` field, read without importing json
    (~2 ms) when it has the form symrail writes: ``[]`` or ``["a.py", "b.toml"]``, no
    escapes, no control characters."""
    if field == "[]":
        return []
    if len(field) >= 4 and field[:2] == '["' and field[-2:] == '"]' and "\\" not in field:
        names = field[2:-2].split('", "')
        if not any('"' in n or any(c < " " for c in n) for n in names):
            return names
    import json
    return json.loads(field)


def _check_integrity():
    """Warn when this file was edited by hand or its model's sources changed."""
    import os
    import warnings
    try:
        with open(__file__, encoding="utf-8") as fh:
            text = fh.read()
    except (OSError, TypeError):
        return
    head, mark, rest = text.partition("\n# file-sha256: ")
    stated, _, rest = rest.partition("\n")
    fields = {}
    for line in head.splitlines():
        if line.startswith("# ") and ": " in line:
            key, _, value = line[2:].partition(": ")
            fields[key] = value
    sha256 = _sha256()
    if not mark or sha256((head + "\n" + rest).encode()).hexdigest() != stated:
        warnings.warn(f"{__file__} was edited after generation (its file-sha256 differs); "
                      f"regenerate it with symrail generate", RuntimeWarning, stacklevel=3)
        return
    models = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "models")
    try:
        names = _source_names(fields.get("sources", "[]"))
    except ValueError:
        names = None
    if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
        warnings.warn(f"{__file__}: its sources field is not a list of file names; "
                      f"regenerate it with symrail generate", RuntimeWarning, stacklevel=3)
        return
    paths = [os.path.join(models, os.path.basename(n)) for n in names]
    if names and all(os.path.isfile(p) for p in paths):
        h = sha256()
        for n, p in zip(names, paths):
            with open(p, "rb") as fh:
                h.update(n.encode("utf-8", "surrogateescape") + b"\0" + fh.read() + b"\0")
        if h.hexdigest() != fields.get("sources-sha256"):
            warnings.warn(f"{__file__}: its model sources ({', '.join(names)}) changed since "
                          f"generation; regenerate it with symrail generate",
                          RuntimeWarning, stacklevel=3)


_check_integrity()
