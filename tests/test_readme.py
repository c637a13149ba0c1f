"""The README's Python example runs as written, and its quick start has exactly two commands."""

import re

import numpy as np

from conftest import REPO

README = (REPO / "README.md").read_text()


def test_quick_start_has_the_two_commands():
    block = README.split("## Quick start", 1)[1].split("```", 2)[1]
    lines = [x for x in block.splitlines() if x.strip()]
    assert lines == ['pip install -e . && symrail reproduce --out results',
                     'pip install -e ".[test]" && pytest']


def test_python_example_runs(monkeypatch):
    monkeypatch.chdir(REPO)
    code = re.search(r"```python\n(.*?)```", README, re.S).group(1)
    ns = {}
    exec(compile(code, "README.md", "exec"), ns)
    # closed form of the damper (series kb - c), independently of symrail
    w = 2 * np.pi * 10
    assert abs(ns["k10"] - 1j * w * 3.8e4 * 9.5e6 / (9.5e6 + 1j * w * 3.8e4)) < 1e-6 * abs(ns["k10"])
    assert ns["H"].shape == (3, 2, 1, 500) and ns["Hv"].shape == (3, 3, 2, 500)
    assert ns["ss"].nstates == 3 and ns["ss"].output_labels == ["a_body", "x_node"]


def test_every_python_block_runs_in_sequence(monkeypatch):
    # the bogie-vehicle example continues the first one (f, symrail); its PSD equals the
    # delayed sum written here, with the delays 0, a/V, d/V, (d + a)/V from the TOMLs
    # (d = 17.5 m, a = 2.5 m) and the ERRI low formula of symrail.track
    monkeypatch.chdir(REPO)
    ns = {}
    blocks = re.findall(r"```python\n(.*?)```", README, re.S)
    assert len(blocks) >= 2
    for code in blocks:
        exec(compile(code, "README.md", "exec"), ns)
    f, V, P = ns["f"], ns["V"], ns["P"]
    assert P.shape == (2, 3, f.size)
    H = ns["bogies"].frf(f, kp=9e6)
    tau = np.array([0.0, 2.5, 17.5, 20.0]) / V
    G = np.einsum("oif,if->of", H, np.exp(-2j * np.pi * tau[:, None] * f))
    from symrail.track import temporal_psd
    np.testing.assert_allclose(P[1], np.abs(G) ** 2 * temporal_psd("erri-low", f, V),
                               rtol=1e-10, atol=1e-12 * P[1].max())
