"""Shared fixtures: the repository root, the paper's models and their derivations, and the
committed generated modules imported by path (``generated/NAME.py``).

Builds and derivations are cached once per session (the functions below) and handed to
each test module through module-scoped fixtures, so the whole suite derives each model once.
"""

import functools
import importlib.util
import os
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]
MODELS = REPO / "models"
GENERATED = REPO / "generated"


@functools.lru_cache(maxsize=None)
def _load(name, **options):
    from symrail.codegen import load_model
    model, _ = load_model(MODELS / f"{name}.py", **options)
    return model


@functools.lru_cache(maxsize=None)
def _derived(name, **options):
    from symrail.statespace import state_space
    system = _load(name, **options).derive()
    return system, state_space(system)


@functools.lru_cache(maxsize=None)
def _generated(name):
    path = GENERATED / f"{name}.py"
    spec = importlib.util.spec_from_file_location(f"symrail_test_generated_{name}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@functools.lru_cache(maxsize=None)
def _built(name, **options):
    from symrail.codegen import build
    return build(_load(name, **options))


def import_path(path, name):
    """Import the file ``path`` as a fresh module called ``name`` (not put in sys.modules)."""
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def rehash(text):
    """``text`` with its ``# file-sha256:`` line set to the SHA-256 of the text without that
    line: what anyone editing a generated module can do (written here with hashlib from the
    header's definition in symrail/verify.py's docstring, not with symrail's own function)."""
    import hashlib
    lines = text.split("\n")
    at = next(i for i, line in enumerate(lines) if line.startswith("# file-sha256: "))
    rest = "\n".join(lines[:at] + lines[at + 1:])
    lines[at] = "# file-sha256: " + hashlib.sha256(rest.encode()).hexdigest()
    return "\n".join(lines)


def another_sympy(text, version):
    """``text`` with its generator line naming sympy ``version`` (as another sympy release
    would have written it)."""
    import re
    head, mark, body = text.partition("# ---- body ----\n")
    head = re.sub(r"\(sympy [^)]*\)", f"(sympy {version})", head, count=1)
    return head + mark + body


def scaled_parameters(defaults, rng):
    """Every parameter scaled by ``rng.uniform(0.3, 3)`` (seeded random parameter set)."""
    return {k: v * rng.uniform(0.3, 3.0) for k, v in defaults.items()}


def direct_frf(f_hz, mats, Y):
    """[direct] reference FRF written in the tests: solve ``(K - w^2 M + j w C) X =
    -(Ku + j w Cu - w^2 Mu)`` at each frequency and map ``y = (Y0 + jw Y1 - w^2 Y2)[X; I]``.
    Batched over leading parameter dimensions; returns ``(*batch, n_out, n_in, n_f)``."""
    out = []
    for f in np.atleast_1d(f_hz):
        w = 2 * np.pi * f
        Z = mats["K"] - w ** 2 * mats["M"] + 1j * w * mats["C"]
        R = -(mats["Ku"] + 1j * w * mats["Cu"] - w ** 2 * mats["Mu"])
        X = np.linalg.solve(Z, R)
        eye = np.broadcast_to(np.eye(R.shape[-1]), X.shape[:-2] + (R.shape[-1],) * 2)
        out.append((Y[0] + 1j * w * Y[1] - w ** 2 * Y[2]) @ np.concatenate([X, eye], axis=-2))
    return np.moveaxis(np.array(out), 0, -1)


def subprocess_env(**extra):
    """Environment for subprocesses: this repository on PYTHONPATH."""
    env = dict(os.environ)
    env["PYTHONPATH"] = str(REPO)
    env.update(extra)
    return env


PYTHON = sys.executable


@pytest.fixture(scope="session")
def repo_root():
    """[path] the repository root (holds models/, generated/, symrail/)."""
    return REPO


@pytest.fixture(scope="module")
def paper_model():
    """models/paper_vehicle.py build() with its defaults."""
    return _load("paper_vehicle")


@pytest.fixture(scope="module")
def paper_system(paper_model):
    """The derived SecondOrderSystem of the paper vehicle."""
    return _derived("paper_vehicle")[0]


@pytest.fixture(scope="module")
def paper_ss(paper_model):
    """The SymbolicStateSpace of the paper vehicle."""
    return _derived("paper_vehicle")[1]


@pytest.fixture(scope="module")
def suspension_model():
    """models/secondary_suspension.py build() (one bogie, carbody end blocked)."""
    return _load("secondary_suspension")


@pytest.fixture(scope="module")
def suspension_system(suspension_model):
    return _derived("secondary_suspension")[0]


@pytest.fixture(scope="module")
def paper_generated():
    """generated/paper_vehicle.py imported by path."""
    return _generated("paper_vehicle")


@pytest.fixture(scope="module")
def suspension_generated():
    """generated/secondary_suspension.py imported by path."""
    return _generated("secondary_suspension")


# The four generated models the codegen tests sweep: the two committed files and the two other
# element options of secondary_suspension.py (built in memory).
CASES = {
    "paper_vehicle": ("paper_vehicle", {}, "file"),
    "secondary_suspension": ("secondary_suspension", {}, "file"),
    "damper": ("secondary_suspension", {"element": "damper"}, "built"),
    "coil_spring": ("secondary_suspension", {"element": "coil_spring"}, "built"),
}


@pytest.fixture(scope="module", params=sorted(CASES))
def case(request):
    """(label, SecondOrderSystem, SymbolicStateSpace, generated module) for each model."""
    name, options, kind = CASES[request.param]
    system, ss = _derived(name, **options)
    module = _generated(name) if kind == "file" else _built(name, **options)
    return request.param, system, ss, module


@pytest.fixture
def rng():
    """A seeded generator (fresh per test)."""
    return np.random.default_rng(20240611)


SLOW_FILES = (
    "tests/test_benchmarks.py",
    "tests/test_docs.py",
    "tests/test_figures.py",
    "tests/test_notebooks.py",
    "tests/test_packaged.py",
)
"""Test files whose every test takes a second or more (notebooks, the docs build, figures,
benchmarks smoke runs, a wheel laid out by hand): marked ``slow``."""

SLOW = {
    "tests/test_bad_inputs.py": (
        "test_cli_errors_in_a_real_process_print_one_line",
        "test_doc_table_is_generated_from_the_cases",
        "test_no_case_returns_a_value_and_the_errors_are_the_documented_kinds",
    ),
    "tests/test_cli.py": (
        "test_check_accepts_another_sympy_printing_that_is_numerically_the_same",
        "test_check_flags_a_changed_model_whatever_the_sympy",
        "test_check_flags_a_module_edited_by_hand",
        "test_check_rejects_another_sympy_printing_that_is_numerically_different",
        "test_commands_work_from_any_folder", "test_generate_a_dotted_model_name_keeps_it",
        "test_generate_with_models_dir_dot_and_bare_names",
        "test_model_file_whose_build_returns_no_model",
        "test_optimize_grid_ranges_speed_and_track_options",
        "test_optimize_lists_its_indices_and_refuses_a_file_as_out",
        "test_show_a_model_without_a_grounded_element",
        "test_show_damper_state_space_is_the_closed_form",
        "test_show_parenthesises_a_negative_sum",
        "test_show_state_space_of_a_large_model_is_refused_before_any_work",
        "test_show_suspension_static_stiffness",
    ),
    "tests/test_cli_conventions.py": (
        "test_every_progress_bar_goes_through_the_terminal_check",
    ),
    "tests/test_codegen.py": (
        "test_generate_check_passes_on_a_fresh_copy",
        "test_generated_module_needs_neither_sympy_nor_control",
        "test_interface_matches_the_symbolic_model",
        "test_mck_abcd_frf_equal_lambdify_and_direct_solve",
    ),
    "tests/test_derive.py": (
        "test_energies_of_the_paper_vehicle",
    ),
    "tests/test_design.py": (
        "test_optimize_cli_writes_outputs",
        "test_optimize_the_primary_suspension_of_the_bogie_vehicle",
        "test_optimum_no_worse_than_a_coarse_grid",
    ),
    "tests/test_diagram.py": (
        "test_cli_writes_the_picture",
        "test_every_component_terminal_input_and_output_appears",
        "test_every_kind_of_element", "test_svg_holds_every_name_as_text",
        "test_symbol_counts_follow_the_paper",
    ),
    "tests/test_fe.py": (
        "test_floor_long_edges_strip_mode_and_attachments", "test_plate_convergence_order",
        "test_plate_simply_supported_against_navier",
    ),
    "tests/test_hostile.py": (
        "test_any_text_is_data_in_the_generated_module",
        "test_hostile_description_units_and_source_stay_data",
        "test_hostile_model_file_names_and_folders",
        "test_tampered_modules_are_reported_and_never_run",
        "test_with_symrails_bytecode_a_tampered_module_is_still_refused",
    ),
    "tests/test_identify.py": (
        "test_cli_identify_air_spring_starts_from_the_stand_in",
        "test_cli_identify_exits_1_when_not_identifiable",
        "test_cli_identify_writes_estimates_and_a_figure",
        "test_fit_recovers_the_parameters_from_a_factor_two_off",
        "test_standard_errors_cover_the_truth_68_percent_of_the_time",
    ),
    "tests/test_import_time.py": (
        "test_a_generated_module_imports_neither_hashlib_nor_json",
        "test_every_documented_name_resolves_after_a_bare_import",
        "test_the_verifiers_walk_is_that_of_ast",
    ),
    "tests/test_install.py": (
        "test_import_symrail_from_the_folder_holding_a_clone",
    ),
    "tests/test_integrity.py": (
        "test_changed_model_file_warns_at_import_and_fails_the_check",
        "test_concurrent_cli_generate_leaves_one_valid_module",
        "test_concurrent_write_module_leaves_one_valid_module",
        "test_hostile_strings_in_the_vehicle_toml_are_rejected_without_side_effect",
        "test_symrail_never_evaluates_strings",
    ),
    "tests/test_modal_op2.py": (
        "test_record_check_property",
    ),
    "tests/test_numbers.py": (
        "test_paper_vehicle_huge_damping_and_stiff_springs_are_right_and_silent",
        "test_paper_vehicle_stiff_bushing_warns_then_refuses_naming_kb",
        "test_paper_vehicle_tiny_damping_is_right",
        "test_residue_method_raises_where_it_would_be_wrong",
    ),
    "tests/test_paper.py": (
        "test_reproduce_writes_every_file_with_the_contract_columns",
    ),
    "tests/test_properties.py": (
        "test_frf_equals_state_space_and_direct_solve",
        "test_mck_symmetric_and_positive_semidefinite", "test_parallel_elements_add",
        "test_series_elements_add_their_compliances",
        "test_two_port_is_passive_and_reciprocal",
    ),
    "tests/test_staleness.py": (
        "test_a_difference_no_numeric_trial_would_see_is_caught",
    ),
    "tests/test_study.py": (
        "test_a_killed_worker_loses_and_duplicates_no_row",
        "test_cli_on_a_cluster_by_its_address_and_on_local_workers",
        "test_interrupted_local_study_resumes_to_the_uninterrupted_rows",
        "test_summary_lists_every_index_column",
        "test_the_cluster_is_two_single_thread_processes_on_the_loopback",
    ),
    "tests/test_timedomain.py": (
        "test_welch_psd_matches_frf_psd",
    ),
    "tests/test_topology.py": (
        "test_random_massless_networks_match_the_direct_solve",
        "test_random_networks_symbolic_twin_agrees",
    ),
    "tests/test_user_files.py": (
        "test_an_interrupted_reproduce_can_be_rerun",
        "test_reproduce_leaves_the_users_files_alone_and_counts_what_it_wrote",
        "test_reproduce_refuses_a_file_of_its_own_edited_since",
    ),
}
"""Tests of other files that take half a second or more (subprocesses, CLI runs, large
models, property searches), by file: marked ``slow``.  ``pytest -m "not slow"`` is the quick
subset for iteration (well under a minute); the full suite still runs them all.
tests/test_quick_subset.py checks that every name here is a test of its file."""


def pytest_collection_modifyitems(config, items):
    """Mark the tests of SLOW_FILES and SLOW ``slow`` (the quick subset leaves them out)."""
    for item in items:
        path, _, rest = item.nodeid.partition("::")
        name = rest.split("[", 1)[0]
        if path in SLOW_FILES or name in SLOW.get(path, ()):
            item.add_marker(pytest.mark.slow)
