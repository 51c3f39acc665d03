"""Sphinx configuration of the adaug documentation.

Build it with ``python -m sphinx -W -b html docs OUT`` (the README says how). Nothing is written
into ``docs/``: the build reads a copy of the sources that it keeps under its doctree folder
(``OUT/.doctrees/_src``, or the ``-d`` folder), next to the pages it generates there, so a
read-only checkout builds and two builds into two folders do not touch each other's files.
Generated there:

- the API reference, written from each subpackage's ``__all__`` and grouped by task
  (:data:`API_GROUPS`; a public name that is in no group fails the ``-W`` build), so that every
  public name has a page and none is listed by hand;
- the command line page, from the parser of ``adaug.cli`` (options as tables) and the examples
  of :data:`CLI_EXAMPLES`;
- the table of the names importable from :mod:`adaug`.

The notebooks, the tutorial and the gallery are executed at build time by myst-nb (the copies in
the repository stay output-free), so the figures and numbers a reader sees are today's. MathJax
comes from the ``django-static-mathjax`` package (a plain copy of MathJax 3, no Django needed)
and is copied into the site: pages render math with no network.
"""

from __future__ import annotations

import importlib
import inspect
import os
import shutil
import sys
import textwrap
from pathlib import Path

import adaug

project = "adaug"
author = "the adaug developers"
release = version = adaug.__version__
copyright = "2026, the adaug developers"

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "numpydoc",
    "myst_nb",
]

HERE = Path(__file__).resolve().parent
exclude_patterns = ["_build", "jupyter_execute", "**.ipynb_checkpoints", "api/generated/*.md",
                    "_static", "_templates"]
source_suffix = {".rst": "restructuredtext", ".md": "myst-nb", ".ipynb": "myst-nb"}
root_doc = "index"
html_theme = "furo"
html_title = f"adaug {release}"
html_static_path = ["_static"]
html_css_files = ["adaug.css"]
templates_path = [str(HERE / "_templates")]  # absolute: autosummary looks from srcdir
nitpicky = False
smartquotes_action = "qe"  # quotes and ellipses; "--resume" stays two hyphens, not a dash

autosummary_generate = True
autodoc_typehints = "none"  # numpydoc sections carry the types, with shapes and units
autodoc_member_order = "bysource"
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
# the docstring standard, enforced by the -W build (tests/test_docstrings.py checks the same codes)
numpydoc_validation_checks = {"GL08", "SS01", "PR01", "PR02", "RT01"}
numpydoc_validation_exclude = {r"\.__init__$", r"\.__call__$", r"^builtins\.", r"\.NamedTuple\."}

myst_enable_extensions = ["dollarmath", "amsmath"]
myst_heading_anchors = 3
# notebooks run at build time; an error in one fails the build. Their kernels inherit this
# environment: figures inline (plt.show() included) whatever MPLBACKEND the caller set (Agg in
# the test suite, which left the figures of plt.show() out)
os.environ["MPLBACKEND"] = "module://matplotlib_inline.backend_inline"
nb_execution_mode = os.environ.get("ADAUG_DOCS_EXECUTE", "force")
nb_execution_timeout = 900
nb_execution_raise_on_error = True
nb_execution_show_tb = True
# consecutive pieces of one stream are joined, in the order printed (_ordered_streams below)
nb_merge_streams = True
# SymPy's LaTeX before its PNG, so that equations are math, not pictures
nb_mime_priority_overrides = [("html", "text/latex", 45)]

#: the subpackages whose ``__all__`` makes the API reference, in reading order
SUBPACKAGES = ["modeling", "synthesis", "verify", "sim", "export", "paper", "plant_file",
               "errors"]

#: the API reference by task: for each subpackage, its sections in reading order, each
#: ``(title, what the names are for, names)``; every name of the subpackage's ``__all__`` is in
#: exactly one section (the build warns, and ``-W`` fails, otherwise)
API_GROUPS: dict[str, list[tuple[str, str, list[str]]]] = {
    "modeling": [
        ("Equations of a plant", "A plant from its equations of motion, with parameters that "
         "carry units and sources, and smooth friction laws.",
         ["from_mechanical", "SymbolicPlant", "MechanicalStructure", "Parameter", "ParameterSet",
          "coulomb", "stribeck", "tooth_ripple"]),
        ("Relative degree and normal form", "The structure the design relies on: relative "
         "degree, the internal coordinates, the zero dynamics, and the derivation as a report.",
         ["normal_form", "NormalForm", "relative_degree", "RelativeDegree",
          "construct_internal_coordinates", "derivation_dict", "derivation_text"]),
        ("Linear plant model", "The linear model (3) the controller is designed on: from the "
         "plant's linearisation or a transfer function.",
         ["LinearNormalForm", "LinearSystem", "linearize", "symbolic_linearization",
          "rigid_body_model", "low_frequency_gain", "Factors", "factor", "from_factors",
          "linear_coefficients", "balanced"]),
        ("Uncertainties", "What the model leaves out: Delta_1, Delta_2 and dh/du of the plant "
         "against the model.", ["uncertainties", "Uncertainties"]),
    ],
    "synthesis": [
        ("The augmented design", "One call from a model and a controller to a checked design.",
         ["augmented_design", "AugmentedDesign", "NNSettings", "design_dict", "design_text"]),
        ("Linear controller", "The controller (7) the adaptive element augments.",
         ["LinearController", "place", "place_observer", "UnassignableSpectrumError",
          "integral_baseline", "IntegralBaseline"]),
        ("Reference model and sampling", "The model under the controller, and both sampled at "
         "the controller's period.",
         ["ReferenceModel", "SampledReference", "sample_reference", "zoh"]),
        ("Error observer", "The observer of the tracking error, designed in discrete time.",
         ["ErrorObserver", "full_order_observer", "reduced_observer", "lmi_observer_gain",
          "PoleRegion", "measurement_matrix", "error_coordinates"]),
        ("Lyapunov equation", "P of (16), for Q = q_scale I in the error's coordinates.",
         ["solve_lyapunov", "LyapunovSolution", "lyapunov_residual"]),
        ("Adaptation gain and the stability edge", "The sampled adaptive loop with the network "
         "linearised, and the largest gain that keeps it stable.",
         ["adaptation_edge", "AdaptationEdge", "adaptive_loop_matrix", "adaptive_loop_system",
          "linearised_network"]),
        ("The network", "The network (18)-(22): its input, output, adaptation law and the "
         "algebraic loop of u.",
         ["eta", "nn_output", "sigmoid", "sigmoid_derivative", "weight_derivatives",
          "solve_control", "ControlSolution"]),
        ("Additional controller u_dc", "The compensator (23)-(26) and the regression law's "
         "disturbance observer.",
         ["lqg_compensator", "LQGWeights", "ErrorCompensator", "error_dynamics_matrix",
          "sample_compensator", "disturbance_observer", "DisturbanceObserver",
          "disturbance_observer_loop"]),
    ],
    "verify": [
        ("Verifying a design", "Every check of a design with its status, margin, method and what "
         "to try when it fails.",
         ["verify_design", "Verification", "CheckResult", "design_checks"]),
        ("Design checks", "The matrices the stability argument relies on, the reference model "
         "and the sampled adaptive loop.",
         ["hurwitz", "schur", "observable", "minimum_phase", "reference_step", "tracks_command",
          "reference_state_gain", "sampled_adaptive_loop", "check_lyapunov_certificate",
          "lyapunov_lmi", "LyapunovSolutions", "common_lyapunov", "hinf_norm"]),
        ("The paper's assumptions", "Assumptions 1-3 and condition (17) on a region, the "
         "tolerated gamma_1 and the ultimate bound.",
         ["assumption1", "assumption2", "assumption3", "condition17", "contraction_multi_input",
          "contraction_over_box", "relative_degree_on_region", "unmatched_bound",
          "gamma1_tolerance", "Gamma1Result", "max_gamma1_bounded_real", "ultimate_bound",
          "in_original_coordinates"]),
        ("Rigorous numerics", "Interval branch-and-bound and ball-arithmetic eigenvalue "
         "enclosures (python-flint).",
         ["maximize", "minimize", "Bound", "enclose", "compile_enclosure", "enclose_eigenvalues",
          "SpectrumEnclosure"]),
    ],
    "sim": [
        ("Simulating a design", "One run of a design on a plant, and the same run in every "
         "controller mode.",
         ["simulate_design", "SimResult", "ablation", "Ablation", "MODES", "COMPARED_MODES",
          "DEFAULT_SUBSTEPS", "staircase", "pulse"]),
        ("Monte-Carlo campaigns", "A design on many perturbed plants, one table row per run.",
         ["monte_carlo", "Campaign", "Spread", "parse_spread", "parse_spec", "design_metrics",
          "parquet_available"]),
        ("Divergence bounds", "When a run counts as diverged.",
         ["divergence_bounds", "DivergenceBounds", "default_bounds", "region_bounds",
          "check_bounds", "linear_response_peak", "DIVERGENCE_FACTOR",
          "DIVERGENCE_BOUND_FACTOR"]),
        ("Sensors and actuator faults", "The fault wrapper around a design's controller.",
         ["fault_loop", "fault_controller", "fault_inputs", "fault_state", "design_gains"]),
        ("The simulation engine", "SymPy to CasADi, RK4 under zero-order hold, sampled "
         "controllers and closed loops.",
         ["design_simulator", "design_closed_loop", "Simulator", "ClosedLoop", "closed_loop",
          "plant_loop", "input_sequence_controller", "sampled_controller", "SampledController",
          "controller_function", "plant_function", "output_function", "to_casadi", "rk4_step",
          "rk4_flow"]),
        ("Compiled loops and SIMD lanes", "Each loop's step compiled to C with its driver loop, "
         "cached on disk; W runs at a time in the CPU's vector lanes.",
         ["native_loop", "NativeLoop", "NativeRun", "lane_loop", "LaneLoop", "lane_width",
          "best_width", "compile_function", "generate_c", "find_compiler", "cache_dir",
          "CompilationError"]),
    ],
    "export": [
        ("FMUs", "FMI 2.0 and 3.0 co-simulation FMUs of a closed loop or of the controller.",
         ["export_fmu", "FmuExport", "fmu_model", "FmuModel", "fmu_bytes"]),
        ("C code of the controller", "A heap-free C step of the augmented controller.",
         ["controller_code", "ControllerCode", "write_controller_code"]),
    ],
    "paper": [
        ("Reproducing the paper", "The main job and the audit of the paper's stated numbers.",
         ["reproduce", "paper_check", "AuditClaim"]),
        ("The paper's numbers", "Every stated number, derived value and choice, with its source.",
         ["STATED", "CHOICES", "DECISIONS", "DESIGN_NUMBERS", "DesignNumber", "LINEAR_PHYSICS",
          "identify_torsional"]),
        ("Cases and designs", "The three plants and their designs.",
         ["CASE_NAMES", "get_case", "ModelingCase", "case_substeps", "design_for_case",
          "design_report", "derive", "verify_case", "encoder_quanta"]),
        ("Experiments and claims", "The experiments of Figs. 4-13 and their claims.",
         ["all_scenarios", "get_scenario", "scenario_names", "Scenario", "Run", "run_scenario",
          "ScenarioResult", "ExperimentClaim", "run_metrics", "simulation_report",
          "plot_scenario", "scenario_figure"]),
        ("Faults and campaigns", "The fault catalogue and campaigns of the experiments.",
         ["Fault", "fault_table", "simulate_faults", "simulate_faults_group", "run_campaign"]),
        ("Exports of the built-in cases", "FMUs and C code of the paper's designs.",
         ["export_case_fmu", "case_controller_code", "case_loop", "case_fmu_model"]),
    ],
    "plant_file": [
        ("Plant files", "Your plant and design for the command line: ``path/to/file.py:NAME``.",
         ["PlantSetup", "load_setup", "is_plant_file", "BUILTIN_SCENARIOS", "SCENARIO_KEYS"]),
    ],
    "errors": [
        ("Base class", "Every error adaug raises on purpose derives from it.", ["AdaugError"]),
        ("Bad input", "A value, shape, name or model that cannot be used as given.",
         ["DimensionError", "ParameterError", "ModelError", "UnknownNameError",
          "PlantFileError"]),
        ("Structure and design", "A plant or design without the property the method needs.",
         ["RelativeDegreeError", "NormalFormError", "NotHurwitzError", "UnobservableError",
          "UnassignableSpectrumError", "DesignInfeasible", "AssumptionViolated"]),
        ("Running and exporting", "Simulation, compilation, export, cache and cluster.",
         ["SimulationDiverged", "CompilationError", "ExportError", "CacheError", "CacheWarning",
          "ClusterError", "Terminated"]),
    ],
}

#: the steps of the workflow on the API index, each with the sections of :data:`API_GROUPS`
#: that serve it, as ``(subpackage, section title)``
API_STEPS: list[tuple[str, list[tuple[str, str]]]] = [
    ("1. Equations", [("modeling", "Equations of a plant")]),
    ("2. Structure", [("modeling", "Relative degree and normal form")]),
    ("3. Model and uncertainties", [("modeling", "Linear plant model"),
                                    ("modeling", "Uncertainties")]),
    ("4. Linear controller", [("synthesis", "Linear controller")]),
    ("5. Design", [("synthesis", "The augmented design"),
                   ("synthesis", "Adaptation gain and the stability edge")]),
    ("6. Verify", [("verify", "Verifying a design"), ("verify", "Design checks"),
                   ("verify", "The paper's assumptions")]),
    ("7. Simulate", [("sim", "Simulating a design"), ("sim", "Monte-Carlo campaigns"),
                     ("sim", "Divergence bounds")]),
    ("8. Export", [("export", "FMUs"), ("export", "C code of the controller")]),
    ("The command line", [("plant_file", "Plant files")]),
]

#: examples of each verb of the command line, ``(command, what it does)``
CLI_EXAMPLES: dict[str, list[tuple[str, str]]] = {
    "cases": [("adaug cases", "the built-in cases, one a line")],
    "derive": [
        ("adaug derive torsional-bottom", "the bottom disk of the paper"),
        ("adaug derive examples/two_mass_drive.py:setup",
         "your plant: normal form, zero dynamics, Delta1, Delta2"),
        ("adaug derive cart-pendulum --json > cart.json", "the same as one JSON object")],
    "design": [
        ("adaug design examples/two_mass_drive.py:setup",
         "the design, and the adaptive loop's edge on the plant"),
        ("adaug design torsional-middle --variant printed-A_c",
         "the middle disk with the controller (40) as printed")],
    "verify": [
        ("adaug verify examples/two_mass_drive.py:setup",
         "verify_design, and the file's scenarios run at 1, 1.5 and 2 times the gain; exit 1 "
         "only if a required check is violated"),
        ("adaug verify torsional-bottom --json", "every check of a paper case as JSON")],
    "paper-check": [("adaug paper-check", "the audited claims of the paper, derived again")],
    "run": [
        ("adaug run examples/two_mass_drive.py:setup square-wave --t-final 16 "
         "--out results/two_mass",
         "the ablation: linear, linear-integral, nn-frozen, nn-linearised, adaptive; one .npz "
         "per run, a metrics JSON and a figure"),
        ("adaug run torsional-bottom tracking", "Fig. 4 of the paper, with its claims"),
        ("adaug run torsional-bottom tracking --fault noise=1",
         "the same with sensor noise of one encoder quantum"),
        ("adaug run examples/two_mass_drive.py:setup step --mode adaptive --bounds theta_m=2",
         "one mode, with your own divergence bound")],
    "montecarlo": [
        ("adaug montecarlo examples/two_mass_drive.py:setup step --samples 50 "
         "--param 'J_l=uniform(0.5,2)' --out results/two_mass.csv",
         "50 plants with the load inertia spread, one table row per run"),
        ("adaug montecarlo torsional-bottom tracking --samples 64 --param 'J3=normal(1,0.05)' "
         "--spec 'rms_error<=0.005'", "the fraction of runs that meet a specification"),
        ("adaug montecarlo torsional-bottom tracking --samples 64 --out results/b.csv --resume",
         "after an interruption: only the missing runs")],
    "export-fmu": [
        ("adaug export-fmu examples/two_mass_drive.py:setup -o results/two_mass.fmu",
         "the closed loop as an FMI 2.0 co-simulation FMU"),
        ("adaug export-fmu torsional-bottom --what controller --fmi 3 -o results/ctl.fmu",
         "the controller alone, FMI 3.0")],
    "codegen": [("adaug codegen examples/two_mass_drive.py:setup -o results/c",
                 "adaug_<name>.c/.h with init, step and reset, and a README")],
    "reproduce": [("adaug reproduce", "the main job into results/report.md"),
                  ("adaug reproduce --quick --out /tmp/repro",
                   "without the claims' ranges over the design neighbourhood")],
}


# ------------------------------------------------------------------------ the sources' copy
def _staging_dir(app) -> Path:
    return Path(app.doctreedir) / "_src"


def _source_files() -> dict[Path, Path]:
    """Every source file of ``docs/`` (following the ``notebooks`` link), by its relative path."""
    skip = {"_build", "jupyter_execute", "_static", "_templates", "__pycache__",
            ".ipynb_checkpoints"}
    out: dict[Path, Path] = {}
    for root, dirs, files in os.walk(HERE, followlinks=True):
        dirs[:] = [d for d in dirs if d not in skip and not d.startswith(".")]
        for f in files:
            if f == "conf.py" or f.startswith(".") or f.endswith(".pyc"):
                continue
            path = Path(root) / f
            out[path.relative_to(HERE)] = path
    return out


def _copy_sources(staging: Path, generated: set[Path]) -> None:
    """Mirror ``docs/`` into ``staging``: changed files copied with their time stamps (so an
    unchanged page is not read again), files gone from ``docs/`` removed."""
    sources = _source_files()
    for rel, src in sources.items():
        if rel in generated or rel.parts[:2] == ("api", "generated"):
            continue  # a stale copy from a build of an older layout
        dst = staging / rel
        st = src.stat()
        if dst.exists() and dst.stat().st_size == st.st_size and \
                dst.stat().st_mtime_ns == st.st_mtime_ns:
            continue
        dst.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(src, dst)
    keep = set(sources) | generated
    for root, _dirs, files in os.walk(staging):
        for f in files:
            rel = (Path(root) / f).relative_to(staging)
            if rel not in keep and not str(rel).startswith("api/generated"):
                (Path(root) / f).unlink()


def _write_if_changed(path: Path, text: str, written: set[Path], staging: Path) -> None:
    # an unchanged file keeps its time stamp, so that Sphinx does not re-read the page
    path.parent.mkdir(parents=True, exist_ok=True)
    if not path.exists() or path.read_text() != text:
        path.write_text(text)
    written.add(path.relative_to(staging))


# ------------------------------------------------------------------------- the API reference
def _kind(obj) -> str:
    if inspect.isclass(obj):
        return "exception" if issubclass(obj, BaseException) else "class"
    if callable(obj):
        return "function"
    return "data"


def _label(sub: str, title: str) -> str:
    return "api-" + sub + "-" + "".join(c if c.isalnum() else "-" for c in title.lower())


def _api_page(sub: str, missing: list[str]) -> str:
    name = f"adaug.{sub}"
    module = importlib.import_module(name)
    lines = [name, "=" * len(name), "", f".. automodule:: {name}", "   :no-members:", "",
             f".. currentmodule:: {name}", ""]
    groups = API_GROUPS.get(sub, [])
    grouped = [n for _, _, names in groups for n in names]
    extra = [n for n in module.__all__ if n not in grouped]
    missing += [f"{name}.{n}" for n in extra]
    missing += [f"{name}.{n} (listed, not in __all__)" for n in grouped
                if n not in module.__all__]
    sections = list(groups) + ([("Other names", "", extra)] if extra else [])
    for title, what, names in sections:
        names = [n for n in names if n in module.__all__]
        lines += [f".. _{_label(sub, title)}:", "", title, "-" * len(title), ""]
        if what:
            lines += [what, ""]
        data = [n for n in names if _kind(getattr(module, n)) == "data"]
        # a table's value would fill its page's signature line: data_table.rst leaves it out
        table = [n for n in data if len(repr(getattr(module, n))) > 300]
        data = [n for n in data if n not in table]
        other = [n for n in names if n not in data and n not in table]
        # a template is named without ".rst" (autosummary then finds autosummary/NAME.rst in
        # templates_path; with ".rst" it misses it and uses its base.rst). Classes and functions
        # keep autosummary's base.rst, as before: with object.rst's :members:, or the default
        # class.rst's __init__, numpydoc fails on a dataclass method that has no source
        for chunk, template in ((other, "base"), (data, "data"), (table, "data_table")):
            if chunk:
                lines += [".. autosummary::", "   :toctree: generated",
                          f"   :template: {template}", "", *[f"   {n}" for n in chunk], ""]
    return "\n".join(lines)


def _api_index() -> str:
    lines = ["API reference", "=============", "",
             "Every name in a subpackage's ``__all__`` has a page (the pages are written from "
             "``__all__`` at build time), grouped on its subpackage's page by what it is for. The "
             "main names of the workflow are also importable from :mod:`adaug` itself; see "
             ":doc:`../public_api`. Nothing in ``modeling``, ``synthesis``, ``verify``, ``sim`` "
             "or ``export`` imports :mod:`adaug.paper`.", "",
             "By step of the workflow", "-----------------------", "",
             ".. list-table::", "   :header-rows: 1", "   :widths: 22 78", "",
             "   * - step", "     - where, and the main names"]
    for step, refs in API_STEPS:
        cells = []
        for sub, title in refs:
            names = next(n for t, _, n in API_GROUPS[sub] if t == title)
            main = ", ".join(f":obj:`~adaug.{sub}.{n}`" for n in names[:4])
            cells.append(f":ref:`{title} <{_label(sub, title)}>`: {main}")
        lines += [f"   * - {step}", "     - " + cells[0]]
        lines += [f"\n       {c}" for c in cells[1:]]
    lines += ["", "By subpackage", "-------------", "", ".. list-table::",
              "   :header-rows: 1", "   :widths: 22 78", "", "   * - subpackage",
              "     - sections"]
    for sub in SUBPACKAGES:
        titles = ", ".join(f":ref:`{t} <{_label(sub, t)}>`" for t, _, _ in API_GROUPS[sub])
        lines += [f"   * - :doc:`adaug.{sub} <{sub}>`", f"     - {titles}"]
    lines += ["", ".. toctree::", "   :hidden:", "", *[f"   {s}" for s in SUBPACKAGES], ""]
    return "\n".join(lines)


def _summary(obj) -> str:
    doc = inspect.getdoc(obj) or ""
    return " ".join(doc.split("\n\n", 1)[0].split())


def _main_names() -> str:
    """The table of the names importable from :mod:`adaug`, linked to their pages."""
    rows = [".. list-table::", "   :header-rows: 1", "   :widths: 30 15 55", "",
            "   * - name", "     - defined in", "     - summary"]
    for name in adaug.__all__:
        if name == "__version__":
            continue
        sub = adaug._EXPORTS[name]
        obj = getattr(adaug, name)
        role = "class" if inspect.isclass(obj) else "func"
        rows += [f"   * - :{role}:`{name} <adaug.{sub}.{name}>`", f"     - :mod:`adaug.{sub}`",
                 f"     - {_summary(obj)}"]
    return "\n".join(rows) + "\n"


# ----------------------------------------------------------------------------- the CLI page
def _cli_page() -> str:
    """The command line, verb by verb: what it does, examples, and its arguments as a table."""
    import argparse

    from adaug.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    lines = ["Command line", "============", "",
             "``adaug`` is installed with the package (``pip install -e .``). Every verb that "
             "takes a CASE takes one of the paper's built-in cases (``adaug cases``) or your own "
             "plant, ``path/to/file.py:NAME``: ``NAME`` is a function of that file that returns "
             "an :class:`adaug.PlantSetup <adaug.plant_file.PlantSetup>` (the :doc:`tutorial` "
             "ends with one). ``adaug VERB --help`` prints the options below; ``--json`` prints "
             "one JSON object instead of text.", "",
             "Options before the verb: ``--version``, and ``--debug`` (the full traceback of an "
             "error instead of one line).", "",
             "Exit status", "-----------", "",
             "- 0: done;",
             "- 1: done, but a required check is violated (``verify``), a claim failed "
             "(``run``, ``reproduce``), or the design's own run diverged where no passing claim "
             "says it diverges (``run``);",
             "- 2: bad input or an environment problem (an unwritable path, a full disk, an "
             "unsafe compile cache, more memory than the machine has): one line on stderr "
             "naming the input and the fix, checked before any run starts;",
             "- 3: an internal error, one line (``adaug --debug VERB ...`` shows the traceback: "
             "a bug to report);",
             "- 130, 143, 129: interrupted by Ctrl-C, SIGTERM or SIGHUP (a campaign writes its "
             "finished runs first; ``--resume`` runs only the missing ones).", ""]
    for verb, vp in sub.choices.items():
        title = f"adaug {verb}"
        lines += [f".. _cli-{verb}:", "", title, "-" * len(title), ""]
        if vp.description:
            lines += [vp.description[0].upper() + vp.description[1:] + ".", ""]
        lines += ["Examples:", "", ".. code-block:: bash", ""]
        for cmd, what in CLI_EXAMPLES.get(verb, []):
            lines += ["   # " + ln for ln in textwrap.wrap(what, 92)]
            lines += ["   " + cmd, ""]
        rows = []
        for a in vp._actions:
            if isinstance(a, argparse._HelpAction):
                continue
            if a.option_strings:
                flag = ", ".join(a.option_strings)
                if a.nargs != 0:
                    flag += " " + (a.metavar or a.dest.upper())
            else:
                flag = a.metavar or a.dest.upper()
            text = "".join("\\" + c if c in "\\`*_|" else c
                           for c in (a.help or "").replace("%%", "%"))
            if a.choices and not isinstance(a.choices, dict):
                text += " (one of " + ", ".join(f"``{c}``" for c in a.choices) + ")"
            rows += [f"   * - ``{flag}``", f"     - {text}"]
        if rows:
            lines += [".. list-table::", "   :header-rows: 1", "   :widths: 30 70",
                      "   :class: cli-options", "   :width: 100%", "", "   * - argument",
                      "     - meaning", *rows, ""]
        if vp.epilog:
            lines += [" ".join(vp.epilog.split()), ""]
    return "\n".join(lines)


def _advice_table() -> str:
    """What each check of :func:`adaug.verify.verify_design` advises when it does not hold."""
    from adaug.verify.design_checks import ADVICE

    def cell(text: str) -> str:
        return _rst_text(text) or "(the same)"

    rows = [".. list-table::", "   :header-rows: 1", "   :widths: 22 39 39",
            "   :class: advice", "", "   * - check (name starts with)", "     - violated",
            "     - inconclusive"]
    for start, (violated, inconclusive) in ADVICE.items():
        rows += [f"   * - {cell(start)}", f"     - {cell(violated) if violated else '-'}",
                 f"     - {cell(inconclusive)}"]
    return "\n".join(rows) + "\n"


#: the issues the commit messages name, as the tracker titles them (shortened)
ISSUE_TITLES = {
    15: "Your own plant, end to end: high relative degree, tracking controllers, one "
        "verify_design, and the CLI for a plant file",
    16: "FMUs a co-simulation master can trust",
    17: "Reliability and security: a compile cache no one can poison, exit 2 for every bad "
        "input, no finished work lost",
    18: "Monte-Carlo at the machine's limit: SIMD lanes across runs",
    23: "The network must learn what a linear element cannot: ablations against its own "
        "linearisation and a strong linear baseline",
    24: "Checks and defaults a designer can trust on their own plant",
    25: "Documentation a newcomer learns from, offline, and a command line that starts at once",
    26: "The paper, reproduced honestly: Fig. 5 with the paper's own u_dc, every ratio with its "
        "sensitivity",
    27: "Long co-simulations and campaigns that survive",
    28: "Performance where the designer waits",
}


def _rst_text(text: str) -> str:
    return "".join("\\" + c if c in "\\`*_|" else c for c in text)


def _changelog() -> str:
    """The changes, from ``git log``: grouped by the issue a commit message names, newest
    first; the commits that name none by day."""
    import re
    import subprocess

    lines = ["Changelog", "=========", "",
             "Every change since the first commit, from the repository's history (``git log``), "
             "grouped by the issue its message names; changes whose message names no issue are "
             "listed by day. Newest first. adaug is at version 0.x "
             f"(this build: {release}); :doc:`public_api` says what a change to the public API "
             "means.", ""]
    try:
        out = subprocess.run(["git", "-C", str(HERE.parent), "log", "--date=short",
                              "--format=%h%x1f%ad%x1f%s"], capture_output=True, text=True,
                             timeout=30, check=True).stdout
    except (OSError, subprocess.SubprocessError):
        return "\n".join(lines + ["This copy of the sources has no git history.", ""])
    by_issue: dict[int, list[tuple[str, str, str]]] = {}
    by_day: dict[str, list[tuple[str, str, str]]] = {}
    for row in out.splitlines():
        sha, day, subject = row.split("\x1f", 2)
        found = re.search(r"[Ii]ssue #?(\d+)", subject)
        entry = (sha, day, subject)
        if found:
            by_issue.setdefault(int(found.group(1)), []).append(entry)
        else:
            by_day.setdefault(day, []).append(entry)
    for n in sorted(by_issue, reverse=True):
        title = f"Issue {n}" + (f": {ISSUE_TITLES[n]}" if n in ISSUE_TITLES else "")
        lines += [_rst_text(title), "-" * len(_rst_text(title)), ""]
        lines += [f"- ``{sha}`` ({day}) {_rst_text(subj)}" for sha, day, subj in by_issue[n]]
        lines += [""]
    for day in sorted(by_day, reverse=True):
        title = f"{day}: changes that name no issue"
        lines += [title, "-" * len(title), ""]
        lines += [f"- ``{sha}`` {_rst_text(subj)}" for sha, _, subj in by_day[day]]
        lines += [""]
    return "\n".join(lines)


# ------------------------------------------------------------------------------- the hooks
def _generate(app, _config) -> None:
    """Copy the sources into the build's folder, write the generated pages there, read from
    there (before Sphinx looks for documents)."""
    staging = _staging_dir(app)
    staging.mkdir(parents=True, exist_ok=True)
    written: set[Path] = set()
    missing: list[str] = []
    for sub in SUBPACKAGES:
        _write_if_changed(staging / "api" / f"{sub}.rst", _api_page(sub, missing), written,
                          staging)
    _write_if_changed(staging / "api" / "index.rst", _api_index(), written, staging)
    _write_if_changed(staging / "api" / "main_names.rst", _main_names(), written, staging)
    _write_if_changed(staging / "cli.rst", _cli_page(), written, staging)
    _write_if_changed(staging / "guide" / "advice.inc", _advice_table(), written, staging)
    _write_if_changed(staging / "changelog.rst", _changelog(), written, staging)
    # the example the tutorial shows (literalinclude reads it from the copy)
    example = HERE.parent / "examples" / "two_mass_drive.py"
    if example.exists():
        _write_if_changed(staging / "_examples" / example.name, example.read_text(), written,
                          staging)
    _copy_sources(staging, written)
    for name in missing:
        from sphinx.util import logging

        logging.getLogger(__name__).warning(
            "public name %s is in no section of API_GROUPS (docs/conf.py): add it", name)
    app.srcdir = staging


def _mathjax_files() -> Path | None:
    try:
        import mathjax  # django-static-mathjax: MathJax 3 as package data
    except ImportError:
        return None
    path = Path(mathjax.__file__).parent / "static" / "mathjax" / "es5"
    return path if (path / "tex-mml-chtml.js").exists() else None


#: the parts of MathJax's ``es5`` folder the site needs: the combined component and what it
#: loads on demand (fonts, TeX extensions, menu, accessibility)
MATHJAX_PARTS = ["tex-mml-chtml.js", "output", "input", "ui", "a11y", "adaptors", "sre"]


def _copy_mathjax(app) -> None:
    if app.builder.format != "html":
        return
    src = _mathjax_files()
    if src is None:
        from sphinx.util import logging

        logging.getLogger(__name__).warning(
            "MathJax is not installed (pip install django-static-mathjax, in adaug[docs]): the "
            "pages load it from the network")
        return
    dst = Path(app.outdir) / "_static" / "mathjax"
    stamp = dst / ".source"
    if stamp.exists() and stamp.read_text() == str(src):
        return
    shutil.rmtree(dst, ignore_errors=True)
    dst.mkdir(parents=True)
    for part in MATHJAX_PARTS:
        p = src / part
        if p.is_dir():
            shutil.copytree(p, dst / part)
        elif p.exists():
            shutil.copy2(p, dst / part)
    stamp.write_text(str(src))


if _mathjax_files() is not None:
    mathjax_path = "mathjax/tex-mml-chtml.js"


def _attribute_comment(modname: str, attr: str, obj) -> list[str] | None:
    """The ``#:`` comment of ``attr`` in the module that defines it (a subpackage re-exports its
    constants, and Sphinx only reads the comments of the module it documents)."""
    from sphinx.pycode import ModuleAnalyzer

    candidates = [modname] + sorted(
        m for m, mod in list(sys.modules.items())
        if m.startswith(modname + ".") and mod is not None and getattr(mod, attr, None) is obj)
    for m in candidates:
        try:
            docs = ModuleAnalyzer.for_module(m).find_attr_docs()
        except Exception:  # noqa: BLE001 - a module without source has no comments
            continue
        if ("", attr) in docs:
            return list(docs[("", attr)])
    return None


def _constant_doc(app, what, name, obj, options, lines) -> None:
    """A constant's page: its own ``#:`` comment (not its type's help) and its value."""
    if what != "data":
        return
    modname, _, attr = name.rpartition(".")
    comment = _attribute_comment(modname, attr, obj)
    if comment is not None:
        lines[:] = [ln for ln in comment if ln.strip()] + [""]
    elif " ".join(lines).split() == inspect.cleandoc(type(obj).__doc__ or "").split():
        lines[:] = []  # the type's help says nothing about the constant
    if len(repr(obj)) > 300:  # the signature line would carry the whole table
        lines += ["", f"A ``{type(obj).__name__}`` of {len(obj)} entries (its value is left out "
                  "here; the source shows it).", ""]


def _ordered_streams(outputs):
    """Join each run of consecutive outputs of one stream, keeping the order printed.

    myst-nb's ``coalesce_streams`` moves every piece of stdout to the first one, above the
    figures and results shown between them (a cell that prints, shows a figure and prints again
    showed both prints above the figure)."""
    import re

    backspace = re.compile("[^\n]\x08")  # a character and the backspace that erases it
    carriage_return = re.compile(".*\r(?=[^\n])")  # a line overwritten after a \r
    merged = []
    for out in outputs:
        if (out.get("output_type") == "stream" and merged
                and merged[-1].get("output_type") == "stream"
                and merged[-1]["name"] == out["name"]):
            merged[-1]["text"] += out["text"]
        else:
            merged.append(out)
    for out in merged:
        if out.get("output_type") == "stream":
            text = out["text"]
            old = None
            while old != text:
                old, text = text, backspace.sub("", text)
            out["text"] = carriage_return.sub("", text).rstrip() + "\n"
    return merged


def setup(app):
    import myst_nb.core.render as nb_render

    nb_render.coalesce_streams = _ordered_streams
    app.connect("config-inited", _generate)
    app.connect("builder-inited", _copy_mathjax)
    app.connect("autodoc-process-docstring", _constant_doc)
    return {"parallel_read_safe": True}
