"""Independent, hand-written cross-check of generated/paper_vehicle.py and
generated/secondary_suspension.py.

The second implementation below is written only from the physics stated in the header
comments of models/reference-vehicle.toml (the conventions: modal carbody with
displacement ``sum_i phi_i(p) q_i``, modal equation ``m_i (q'' + 2 zeta_i w_i q' + w_i^2 q)
= Q_i``; per bogie ``n_dampers`` dampers ``c`` in series with mounting stiffness ``kb`` (one
massless node each) and ``n_springs`` coil springs ``(ks, cs) - ms - (ks, cs)``), and from the
numeric values in that TOML file. It does not use symrail's derivation code: M, C, K and the
input couplings are assembled from the kinetic energy, potential energy and Rayleigh
dissipation of the elements, in coordinates chosen here (8 modal ``q``, then per bogie the
damper nodes and the surge masses), and compared with the generated modules only through
their public interface (``INPUTS``, ``OUTPUTS``, ``PARAMETERS``, ``frf``), mapping inputs and
outputs by name.

Reference values:
- the TOML file models/reference-vehicle.toml (modes, points, suspension, ``ms_27Hz``,
  the static stiffness per bogie ``n_springs * ks / 2 = 1.1e6 N/m`` stated in its comment);
- the closed forms of one bogie's dynamic stiffness with the carbody blocked:
  damper ``K_d(s) = s c kb / (kb + s c)``; coil spring
  ``K_s(s) = k1^2 / (2 k1 + ms s^2)`` with ``k1 = ks + s cs``; bogie
  ``K(s) = n_d K_d + n_s K_s``.
"""

import tomllib

import numpy as np
import pytest

from conftest import MODELS, _generated

TOML = MODELS / "reference-vehicle.toml"
REF = tomllib.loads(TOML.read_text())
SUSP = REF["suspension"]
BODY = REF["carbody"]
MODES = BODY["modes"]
N_D = SUSP["n_dampers"]
N_S = SUSP["n_springs"]

# The bogie inputs and the carbody points they act at (TOML header: "Inputs are the
# vertical displacements of the front and rear bogie frames at the secondary suspension").
HAND_INPUTS = {"z_front": "susp_front", "z_rear": "susp_rear"}
HAND_OUTPUTS = tuple(BODY["outputs"])            # carbody points, vertical acceleration

F = np.linspace(REF["run"]["f_min"], REF["run"]["f_max"], 60)   # [Hz] 0.1 .. 30, 60 points
TOL = 1e-8                                       # relative to each entry's peak magnitude

SUSP_DEFAULTS = {k: float(SUSP[k]) for k in ("c", "kb", "ks", "cs", "ms")}
PARAMETER_SETS = {
    "defaults": {},
    # TOML [sweeps] c_factors: 0.5 x c
    "c_x0.5": {"c": 0.5 * SUSP["c"]},
    # TOML [sweeps] kb_factors 0.25 x kb, with the surge mass retuned to 27 Hz (ms_27Hz)
    "kb_x0.25_ms27Hz": {"kb": 0.25 * SUSP["kb"], "ms": REF["sweeps"]["ms_27Hz"]},
    # seeded random scaling of all five suspension parameters (factor 0.3 .. 3)
    "random": {k: v * f for (k, v), f in zip(
        SUSP_DEFAULTS.items(), np.random.default_rng(20240611).uniform(0.3, 3.0, 5))},
}


@pytest.fixture(scope="module")
def vehicle():
    """generated/paper_vehicle.py imported by path."""
    return _generated("paper_vehicle")


@pytest.fixture(scope="module")
def suspension():
    """generated/secondary_suspension.py imported by path."""
    return _generated("secondary_suspension")


# --------------------------------------------------------------------------- hand model
def bogie_elements(p, n_d=N_D, n_s=N_S):
    """One bogie's secondary suspension as a list of two-node elements.

    Nodes: ``"body"`` (carbody attachment point), ``"bogie"`` (prescribed input),
    ``("d", k)`` (massless node of damper k), ``("s", k)`` (surge mass of spring k).
    Each element is ``(stiffness, damping, node_i, node_j)`` acting on ``x_i - x_j``:
    potential energy ``k (x_i - x_j)^2 / 2``, Rayleigh dissipation ``c (x_i' - x_j')^2 / 2``.
    The damper's mounting stiffness kb is put on the carbody side of the node (the TOML
    header does not fix the side; only the node coordinate depends on it, not the
    transfer behaviour). Returns ``(elements, masses)``, masses ``{node: mass}``.
    """
    elements, masses = [], {}
    for k in range(n_d):
        node = ("d", k)
        elements.append((p["kb"], 0.0, "body", node))      # mounting stiffness kb
        elements.append((0.0, p["c"], node, "bogie"))      # ideal viscous damper c
    for k in range(n_s):
        node = ("s", k)
        elements.append((p["ks"], p["cs"], "body", node))  # upper Kelvin-Voigt half
        elements.append((p["ks"], p["cs"], node, "bogie"))  # lower Kelvin-Voigt half
        masses[node] = p["ms"]                              # surge mass between them
    return elements, masses


def _add_elements(Kf, Cf, Mf, elements, masses, node_vec):
    """Add the elements' energies to full (free + input) matrices. ``node_vec(node)`` is the
    row vector giving the node's displacement in the full coordinates."""
    for k, c, i, j in elements:
        a = node_vec(i) - node_vec(j)
        Kf += k * np.outer(a, a)
        Cf += c * np.outer(a, a)
    for node, m in masses.items():
        a = node_vec(node)
        Mf += m * np.outer(a, a)


def add_modal_carbody(Kf, Cf, Mf):
    """The modal carbody of the TOML header on the first ``len(MODES)`` coordinates:
    ``m_i (q'' + 2 zeta_i w_i q' + w_i^2 q)``. Returns ``point_vec(point)``, the row vector
    of a carbody point's displacement ``sum_i phi_i(p) q_i`` in the full coordinates."""
    for i, mode in enumerate(MODES):
        w = 2 * np.pi * mode["f"]
        Mf[i, i] += mode["modal_mass"]
        Cf[i, i] += 2 * mode["zeta"] * w * mode["modal_mass"]
        Kf[i, i] += w ** 2 * mode["modal_mass"]

    def point_vec(point):
        v = np.zeros(Kf.shape[0])
        v[:len(MODES)] = [mode["phi"][point] for mode in MODES]
        return v
    return point_vec


def assemble_vehicle(**params):
    """Hand assembly of the 20-dof vehicle from models/reference-vehicle.toml.

    Coordinates ``x = [q_1..q_8, (front: 2 damper nodes, 4 surge masses), (rear: same)]``
    and inputs ``u = [z_front, z_rear]``. Energies:
    ``T = sum m_i q_i'^2 / 2 + sum ms s'^2 / 2``,
    ``V = sum m_i w_i^2 q_i^2 / 2 + suspension springs``,
    ``R = sum zeta_i m_i w_i q_i'^2 + suspension dampers`` (modal equation of the TOML
    header), carbody point displacement ``z_p = sum phi_i(p) q_i``.
    Returns ``dict(M, C, K, Cu, Ku, Phi)``: equations ``M x'' + C x' + K x = -(Cu u' + Ku u)``,
    and ``Phi[name]`` the row vector of the output point ``name`` (on the modal block).
    """
    p = {**SUSP_DEFAULTS, **params}
    nq = len(MODES)
    per_bogie = N_D + N_S
    n = nq + len(HAND_INPUTS) * per_bogie
    nu = len(HAND_INPUTS)
    Kf, Cf, Mf = (np.zeros((n + nu, n + nu)) for _ in range(3))
    point_vec = add_modal_carbody(Kf, Cf, Mf)

    elements, masses = bogie_elements(p)
    internal = sorted({nd for e in elements for nd in e[2:] if nd not in ("body", "bogie")})
    assert len(internal) == per_bogie
    for b, (name, point) in enumerate(HAND_INPUTS.items()):
        offset = nq + b * per_bogie

        def node_vec(node, b=b, point=point, offset=offset):
            if node == "body":
                return point_vec(point)
            v = np.zeros(n + nu)
            v[n + b if node == "bogie" else offset + internal.index(node)] = 1.0
            return v

        _add_elements(Kf, Cf, Mf, elements, masses, node_vec)

    assert not Mf[:, n:].any()                           # inputs enter through K and C only
    return {
        "M": Mf[:n, :n], "C": Cf[:n, :n], "K": Kf[:n, :n],
        "Cu": Cf[:n, n:], "Ku": Kf[:n, n:],
        "Phi": {name: point_vec(name)[:n] for name in HAND_OUTPUTS},
    }


def hand_frf(f_hz, **params):
    """Hand FRF: ``x = -(K + j w C - w^2 M)^-1 (Ku + j w Cu) u``, output at point p
    ``-w^2 Phi_p x`` [(m/s^2)/m]. Shape ``(n_out, n_in, n_f)`` in HAND_OUTPUTS x HAND_INPUTS
    order."""
    m = assemble_vehicle(**params)
    Y = np.array([m["Phi"][name] for name in HAND_OUTPUTS])
    out = []
    for f in np.atleast_1d(f_hz):
        w = 2 * np.pi * f
        X = np.linalg.solve(m["K"] + 1j * w * m["C"] - w ** 2 * m["M"],
                            -(m["Ku"] + 1j * w * m["Cu"]))
        out.append(-w ** 2 * (Y @ X))
    return np.moveaxis(np.array(out), 0, -1)


def blocked_bogie_force(f_hz, **params):
    """Force on the blocked carbody end per unit bogie displacement, from the same element
    list (carbody attachment clamped, z_body = 0): the generalised force on the body
    coordinate, ``-(dV/dz_body + dR/dz_body')``, positive up."""
    p = {**SUSP_DEFAULTS, **params}
    elements, masses = bogie_elements(p)
    internal = sorted({nd for e in elements for nd in e[2:] if nd not in ("body", "bogie")})
    n = len(internal)
    labels = internal + ["body", "bogie"]
    Kf, Cf, Mf = (np.zeros((n + 2, n + 2)) for _ in range(3))
    _add_elements(Kf, Cf, Mf, elements, masses, lambda nd: np.eye(n + 2)[labels.index(nd)])
    out = []
    for f in np.atleast_1d(f_hz):
        s = 2j * np.pi * f
        Z = Kf + s * Cf + s ** 2 * Mf
        u = np.array([0.0, 1.0])                        # z_body = 0, z_bogie = 1
        x = np.linalg.solve(Z[:n, :n], -Z[:n, n:] @ u)
        out.append(-(Z[n, :n] @ x + Z[n, n:] @ u))
    return np.array(out)


def closed_form_bogie(f_hz, **params):
    """Closed form (brief/TOML): ``K(s) = n_d s c kb / (kb + s c) + n_s k1^2 / (2 k1 + ms s^2)``,
    ``k1 = ks + s cs``."""
    p = {**SUSP_DEFAULTS, **params}
    s = 2j * np.pi * np.asarray(f_hz, dtype=float)
    Kd = s * p["c"] * p["kb"] / (p["kb"] + s * p["c"])
    k1 = p["ks"] + s * p["cs"]
    Ks = k1 ** 2 / (2 * k1 + p["ms"] * s ** 2)
    return N_D * Kd + N_S * Ks


def peak_relative_error(H, ref):
    """max_f |H - ref| / max_f |ref| for each entry (all axes but the last)."""
    return np.max(np.abs(H - ref), axis=-1) / np.max(np.abs(ref), axis=-1)


# --------------------------------------------------------------------------- tests
def test_names_and_ordering(vehicle):
    """The generated model's inputs and outputs are the TOML's bogie inputs z_front/z_rear
    and its [carbody] outputs (as sets: the comparisons below map by name)."""
    assert set(vehicle.INPUTS) == set(HAND_INPUTS)
    assert len(vehicle.INPUTS) == len(HAND_INPUTS)
    # the floor points, then the strokes (checked against this hand model in test_stroke.py)
    assert vehicle.OUTPUTS == HAND_OUTPUTS + ("stroke_front", "stroke_rear")
    H = vehicle.frf(F[:3])
    assert H.shape == (len(vehicle.OUTPUTS), len(vehicle.INPUTS), 3)


def test_defaults_match_toml(vehicle, suspension):
    """The generated defaults are the TOML's values ([suspension] and [[carbody.modes]]), so
    comparing at the defaults compares the same vehicle."""
    for name in SUSP_DEFAULTS:
        assert vehicle.PARAMETERS[name] == pytest.approx(SUSP_DEFAULTS[name], rel=1e-12)
        assert suspension.PARAMETERS[name] == pytest.approx(SUSP_DEFAULTS[name], rel=1e-12)
    for mode in MODES:
        assert vehicle.PARAMETERS[f"m_carbody_{mode['name']}"] == pytest.approx(
            mode["modal_mass"], rel=1e-12)
        if mode["f"] > 0:
            assert vehicle.PARAMETERS[f"f_carbody_{mode['name']}"] == pytest.approx(
                mode["f"], rel=1e-12)
            assert vehicle.PARAMETERS[f"zeta_carbody_{mode['name']}"] == pytest.approx(
                mode["zeta"], rel=1e-12)


def test_hand_assembly_structure():
    """Sanity of the hand assembly (TOML header): 8 + 2 x (2 + 4) = 20 free dofs, symmetric
    M, C, K; the static bogie stiffness seen by the bounce mode is n_springs ks / 2 per bogie
    (the TOML comment's 1.1e6 N/m), since dampers carry no static load."""
    m = assemble_vehicle()
    assert m["M"].shape == m["C"].shape == m["K"].shape == (20, 20)
    for key in ("M", "C", "K"):
        np.testing.assert_allclose(m[key], m[key].T, rtol=0, atol=0)
    # static condensation onto the carbody modes, bounce entry = 2 bogies x 1.1e6 N/m
    K = m["K"]
    Kc = K[:8, :8] - K[:8, 8:] @ np.linalg.solve(K[8:, 8:], K[8:, :8])
    assert Kc[0, 0] == pytest.approx(2 * N_S * SUSP["ks"] / 2, rel=1e-12)
    assert N_S * SUSP["ks"] / 2 == pytest.approx(1.1e6, rel=1e-12)


@pytest.mark.parametrize("label", sorted(PARAMETER_SETS))
def test_vehicle_frf_matches_hand_model(vehicle, label):
    """generated paper_vehicle.frf == hand FRF (TOML values, energies of the TOML header's
    elements), relative to each (output, input) entry's peak over 60 frequencies in
    0.1-30 Hz, < 1e-8, for frf's default method, method="condensed" and method="direct";
    inputs and outputs mapped by name. Same parameters given to both."""
    params = PARAMETER_SETS[label]
    H_hand = hand_frf(F, **params)
    oi = [list(vehicle.OUTPUTS).index(name) for name in HAND_OUTPUTS]
    ii = [list(vehicle.INPUTS).index(name) for name in HAND_INPUTS]
    for method in ("auto", "condensed", "direct"):
        H_gen = vehicle.frf(F, method=method, **params)[np.ix_(oi, ii)]
        err = peak_relative_error(H_gen, H_hand)
        assert err.max() < TOL, f"{label}/{method}: max peak-relative error {err.max():.3e}\n{err}"


def test_blocked_bogie_hand_vs_closed_form():
    """Hand element assembly with the carbody clamped == closed form
    K(s) = n_d s c kb/(kb + s c) + n_s k1^2/(2 k1 + ms s^2), k1 = ks + s cs, pointwise to
    1e-10, at every parameter set; and K(0) = n_s ks / 2 = 1.1e6 N/m (TOML comment)."""
    for params in PARAMETER_SETS.values():
        np.testing.assert_allclose(blocked_bogie_force(F, **params),
                                   closed_form_bogie(F, **params), rtol=1e-10, atol=0)
    assert blocked_bogie_force([0.0])[0] == pytest.approx(1.1e6, rel=1e-12)
    assert closed_form_bogie(0.0) == pytest.approx(1.1e6, rel=1e-12)


@pytest.mark.parametrize("label", sorted(PARAMETER_SETS))
def test_secondary_suspension_matches_closed_form(suspension, label):
    """generated secondary_suspension: force_carbody per unit z_bogie == +K(s) (closed form).

    Sign found: with z up, a bogie raised by 1 m pushes the blocked carbody end up, and the
    generated module reports this as positive (real part > 0 at 0.1 Hz, ~ +1.1e6 N/m), i.e.
    force_carbody = +K(s) exactly, not -K(s). Compared pointwise (relative 1e-9) and against
    the peak (< 1e-8) at 60 frequencies in 0.1-30 Hz."""
    assert tuple(suspension.INPUTS) == ("z_bogie",)
    assert tuple(suspension.OUTPUTS) == ("force_carbody",)
    params = PARAMETER_SETS[label]
    H = suspension.frf(F, **params)[0, 0]
    K = closed_form_bogie(F, **params)
    assert H[0].real > 0 and K[0].real > 0                     # same sign at 0.1 Hz
    np.testing.assert_allclose(np.abs(H), np.abs(K), rtol=1e-9, atol=0)
    np.testing.assert_allclose(H, K, rtol=1e-9, atol=0)        # force_carbody = +K(s)
    assert peak_relative_error(H, K) < TOL
    if not params:
        assert H[0].real == pytest.approx(1.1e6, rel=1e-3)     # near-static: n_s ks / 2
