"""The `run` command against bad input, each case in its own process: exit 2 and one named
`error:` line per problem (no traceback unless --debug), nothing written; a run that fails:
exit 1, error.txt and the rows before the failure kept."""
from __future__ import annotations

import numpy as np
import pytest

from tests.support.robustness import PAIR

LOOP = PAIR.replace('"J1.phi -> spring.phi_a", ', "").replace(
    '"src.tau -> J1.tau_b"]', '"src.tau -> J1.tau_b", "spring.phi_rel -> spring.phi_a"]')

# (id, system file text or None for the driveline topology, extra argv, text the error names)
BAD = [
    ("toml-syntax", PAIR.replace("stop = 0.01", "stop = "), [], "TOML error: Invalid value (at line 3, column 8)"),
    ("toml-duplicate-table", PAIR + '[blocks.J1]\ntype = "Inertia"\n', [], "Cannot declare ('blocks', 'J1') twice"),
    ("toml-not-text", None, ["--system", "binary.toml"], "not UTF-8"),
    ("block-without-type", PAIR + '[blocks.J3]\nparams = { J = 1.0 }\n', [], "block 'J3': no type"),
    ("block-unknown-key", PAIR.replace('type = "SpringDamper"', 'type = "SpringDamper"\nstiffness = 3'), [],
     "block 'spring': unknown key(s) stiffness"),
    ("algebraic-loop", LOOP, [], "algebraic loop (a cycle of direct feedthrough): spring"),
    ("step-0", PAIR.replace("step = 1e-5", "step = 0"), [], "step = 0 must be a finite number > 0 s"),
    ("step-text", PAIR.replace("step = 1e-5", 'step = "1e-5"'), [], "step = '1e-5' must be a finite number > 0 s"),
    ("J-true", PAIR.replace("J = 2e-3", "J = true"), [], "parameter J = True is out of range"),
    ("stop-0-system", PAIR, ["--stop", "0"], "stop = 0.0 must be a finite number > 0 s"),
    ("stop-nan", None, ["--stop", "nan"], "stop = nan must be a finite number > 0 s"),
    ("stop-inf", None, ["--stop", "inf"], "stop = inf must be a finite number > 0 s"),
    ("gear-6", None, ["--set", "gear=6"], "gear = 6 is not a gear pair of seed 004 Table 1; allowed: 1, 2, 3, 4, 5"),
    ("gear-abc", None, ["--set", "gear=abc"], "gear = 'abc' must be an integer"),
    ("gear-2.5", None, ["--set", "gear=2.5"], "gear = 2.5 must be an integer"),
    ("J-text", None, ["--set", "J_hub=true"], "J_hub = 'true' must be a number [kg.m2]"),
    ("unknown-topology-parameter", None, ["--set", "nosuch=1"], "unknown parameter(s) nosuch"),
    ("set-without-value", None, ["--set", "gear"], "--set 'gear': expected NAME=VALUE"),
    ("set-unknown-block", None, ["--set", "nob.x=1"], "--set nob.x: no block 'nob'"),
    ("block-parameter-text", None, ["--set", "clutch.k_h=abc"], "parameter k_h = 'abc' is out of range"),
    ("tip-below-base", None, ["--set", "mesh.ra_a=1e-6"], "parameter ra_a = 1e-06 is out of range; allowed: above the "
     "base radius"),  # was "math domain error", exit 1
    ("system-is-a-device", None, ["--system", "/dev/zero"], "is not a regular file"),
    ("system-missing", None, ["--system", "missing.toml"], "system file does not exist"),
    ("fmu-is-a-device", PAIR.replace('type = "SpringDamper"', 'type = "SpringDamper"\nfmu = "/dev/zero"'), [],
     "'/dev/zero' is not a regular file"),
    ("out-unwritable", None, ["--out", "/proc/x/run"], "--out '/proc/x/run': cannot write the run folder"),
    ("export-ssp-unwritable", None, ["--export-ssp", "/proc/x.ssp"], "--export-ssp '/proc/x.ssp': cannot write it"),
    ("export-fmu-is-a-folder", None, ["--export-fmu", "."], "--export-fmu '.' is a folder"),
    ("out-not-empty", None, ["--out", "full"], "--out 'full' exists and is not empty; pass --force"),
]


def test_bad_input_is_one_named_line_and_exit_2(tmp_path, run_cases):
    (tmp_path / "binary.toml").write_bytes(b"\xff\xfe\x00name = 1")
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "results.csv").write_text("t\n0\n")
    cases = []
    for i, (_, text, argv, _) in enumerate(BAD):
        head = ["driveline"]
        if text is not None:
            (tmp_path / f"case{i}.toml").write_text(text)
            head = ["--system", f"case{i}.toml"]
        cases.append((head + ["--stop", "0.001"] * ("--stop" not in argv) + argv + ["--no-progress"], tmp_path))
    results = run_cases(cases)
    for (name, _, _, expected), r in zip(BAD, results):
        assert r["rc"] == 2, (name, r)
        lines = r["err"].strip().splitlines()
        assert lines and all(line.startswith("error: ") for line in lines), (name, r["err"])
        assert expected in r["err"], (name, r["err"])
        assert "Traceback" not in r["err"], name
    assert not (tmp_path / "runs").exists() or not any((tmp_path / "runs").iterdir())  # no run folder made
    assert (tmp_path / "full" / "results.csv").read_text() == "t\n0\n"  # not overwritten
    assert not (tmp_path / "x.ssp").exists()


@pytest.mark.slow
def test_debug_shows_the_traceback_and_force_reuses_a_folder(tmp_path, run_cases, pair_toml):
    pair_toml()
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "error.txt").write_text("an old failure\n")
    (tmp_path / "full" / "notes.txt").write_text("mine\n")
    debug, forced = run_cases([
        (["--set", "gear=6", "--debug"], tmp_path),
        (["--system", "pair.toml", "--out", "full", "--force", "--no-plots", "--no-progress", "--engine", "compiled"],
         tmp_path)])
    assert debug["rc"] == 2 and "Traceback" in debug["err"] and "error: --set: driveline: gear = 6" in debug["err"]
    assert forced["rc"] == 0, forced["err"]
    assert not (tmp_path / "full" / "error.txt").exists()  # the previous run's results go ...
    assert (tmp_path / "full" / "notes.txt").read_text() == "mine\n"  # ... and nothing else
    t = np.loadtxt(tmp_path / "full" / "results.csv", delimiter=",", skiprows=1)[:, 0]
    assert len(t) == 101 and t[-1] == pytest.approx(0.01)


def test_failed_runs_exit_1_with_error_txt(tmp_path, run_cases, fmu_dir):
    """An initialization failure (our Inertia FMU played as a foreign block, so only the FMU itself
    checks J) and a run whose spring overflows: exit 1, error.txt, the rows before kept."""
    init = PAIR.replace('params = { J = 2e-3 }', f'params = {{ J = -1.0 }}\nfmu = "{fmu_dir}/Inertia.fmu"')
    (tmp_path / "init.toml").write_text(init)
    (tmp_path / "blowup.toml").write_text(PAIR.replace("c = 4e4", "c = 1e300"))
    common = ["--no-plots", "--no-progress", "--fmus", fmu_dir]
    r_init, r_fmpy, r_blow = run_cases([
        (["--system", "init.toml", "--out", "init", "--engine", "fmu"] + common, tmp_path),
        (["--system", "init.toml", "--out", "init_fmpy", "--engine", "fmpy"] + common, tmp_path),
        (["--system", "blowup.toml", "--out", "blow", "--engine", "compiled"] + common, tmp_path)])
    for r, folder in ((r_init, "init"), (r_fmpy, "init_fmpy")):
        assert r["rc"] == 1, r
        assert "exitInitializationMode returned error" in r["err"] and "parameter J = -1.0" in r["err"], r["err"]
        assert "Traceback (most recent call last):\n" not in r["err"]
        assert "parameter J = -1.0" in (tmp_path / folder / "error.txt").read_text()
    assert r_blow["rc"] == 1, r_blow
    assert "block 'spring', variable 'tau_a/tau_b/tau', t = 1e-05 s: output tau_a = -inf" in r_blow["err"]
    assert "results up to t = 0 s are in" in r_blow["err"]
    kept = np.loadtxt(tmp_path / "blow" / "results.csv", delimiter=",", skiprows=1, ndmin=2)
    assert len(kept) >= 1 and np.isfinite(kept).all()
    assert (tmp_path / "blow" / "error.txt").read_text().startswith("run of 'pair' stopped: block 'spring'")
    assert (tmp_path / "blow" / "metrics.json").exists()


# the `modes` command: (id, system file text or None for the driveline, argv, text the error names)
BAD_MODES = [
    ("unknown-block-type", PAIR.replace('type = "SpringDamper"', 'type = "SpringDampr"'), [],
     "block 'spring': unknown type 'SpringDampr'"),
    ("set-topology-name-on-a-system", PAIR, ["--set", "J=1"],
     "--set J: a system file takes BLOCK.PARAM=VALUE only"),
    ("set-unknown-block", PAIR, ["--set", "nob.J=1"], "--set nob.J: no block 'nob'"),
    ("set-out-of-range", PAIR, ["--set", "J1.J=-1"], "block 'J1' (Inertia): parameter J = -1 is out of range"),
    ("at-not-a-number", None, ["--at", "gear=abc"], "--at 'gear=abc': 'abc' is not a finite number [rad]"),
    ("at-unknown-inertia", None, ["--at", "nosuch=1"], "'nosuch' is not an inertia of the system"),
    ("speed-without-value", None, ["--speed", "gear"], "--speed 'gear': expected INERTIA=NUMBER"),
    ("campbell-one-number", None, ["--campbell", "6000"], "--campbell '6000': expected FROM:TO"),
    ("campbell-reversed", None, ["--campbell", "6000:1000"], "with 0 <= FROM < TO"),
    ("harmonics-0", None, ["--campbell", "100:200", "--harmonics", "0"], "--harmonics 0: at least 1"),
    ("input-unknown", None, ["--campbell", "1000:6000", "--input", "nosuch"], "--input 'nosuch': not a node"),
    ("out-unwritable", None, ["--out", "/proc/x"], "--out '/proc/x': cannot write modes.json into it"),
]


def test_modes_bad_input_is_one_named_line_and_exit_2_with_nothing_written(tmp_path, run_cases):
    cases = []
    for i, (_, text, argv, _) in enumerate(BAD_MODES):
        head = []
        if text is not None:
            (tmp_path / f"m{i}.toml").write_text(text)
            head = ["--system", f"m{i}.toml"]
        cases.append((head + argv + ["--out", f"out{i}"] * ("--out" not in argv), tmp_path))
    for (name, _, argv, expected), r, i in zip(BAD_MODES, run_cases(cases, "modes"), range(len(BAD_MODES))):
        assert r["rc"] == 2, (name, r)
        assert r["err"].startswith("error: ") and r["err"].count("\n") == 1, (name, r["err"])
        assert expected in r["err"], (name, r["err"])
        assert not (tmp_path / f"out{i}").exists(), name  # nothing written, not even modes.json


BAD_STUDY = [
    ("missing", None, ["missing.toml"], "study file '{tmp}/missing.toml' does not exist"),
    ("device", None, ["/dev/zero"], "study file '/dev/zero' is not a regular file"),
    ("not-utf8", b"\xff\xfename = 1", ["s.toml"], "is not a TOML file (not UTF-8 text"),
    ("not-toml", "name = ", ["s.toml"], "not valid TOML"),
    ("list-missing", None, ["--list", "missing.toml"], "does not exist"),
    ("out-unwritable", 'topology = "driveline"\n', ["s.toml", "--out", "/proc/x"],
     "--out '/proc/x': cannot write the study folder"),
    ("workers-0", 'topology = "driveline"\n', ["s.toml", "--workers", "0"], "--workers 0: at least 1"),
    ("two-names-one-parameter", 'topology = "driveline"\n[sweep]\nk1 = [1.0, 2.0]\n"clutch.k1" = [3.0]\n',
     ["s.toml", "--list"], "k1 [sweep] and clutch.k1 [sweep] name one parameter"),
    ("duplicate-values", 'topology = "driveline"\n[sweep]\nk1 = [0.5, 0.5, 1.0]\n', ["s.toml", "--list"],
     "sweep k1: the value(s) 0.5 appear more than once"),
    ("nan-in-range", 'topology = "driveline"\n[sweep]\nH1 = [0.1, nan]\n', ["s.toml", "--list"],
     "sweep H1: nan is not a finite number"),
    ("fixed-also-swept", 'topology = "driveline"\n[fixed]\nk1 = 2.0\n[sweep]\nk1 = [1.0, 3.0]\n',
     ["s.toml", "--list"], "fixed: k1 also swept"),
]


def test_study_bad_input_is_one_named_line_and_exit_2(tmp_path, run_cases):
    cases = []
    for i, (_, text, argv, _) in enumerate(BAD_STUDY):
        cwd = tmp_path / f"c{i}"
        cwd.mkdir()
        if text is not None:
            data = text if isinstance(text, bytes) else f'name = "s{i}"\n{text}'.encode()
            (cwd / "s.toml").write_bytes(data)
        cases.append((argv + ["--no-progress"], cwd))
    for (name, _, _, expected), r, i in zip(BAD_STUDY, run_cases(cases, "study"), range(len(BAD_STUDY))):
        assert r["rc"] == 2, (name, r)
        assert r["err"].startswith("error: ") and "Traceback" not in r["err"], (name, r["err"])
        assert expected.format(tmp=tmp_path / f"c{i}") in r["err"], (name, r["err"])
        assert not (tmp_path / f"c{i}" / "runs").exists(), name


def test_run_applies_set_to_a_system_file(tmp_path, run_cases, pair_toml):
    """--set BLOCK.PARAM on --system used to be ignored without a word: now it is applied (and
    checked), and a topology parameter there is refused."""
    pair_toml()
    bad, topo, ok = run_cases([
        (["--system", "pair.toml", "--set", "J1.J=-1", "--no-progress"], tmp_path),
        (["--system", "pair.toml", "--set", "J=1", "--no-progress"], tmp_path),
        (["--system", "pair.toml", "--set", "spring.c=2e4", "--out", "ok", "--no-plots", "--no-progress",
          "--engine", "compiled"], tmp_path)])
    assert bad["rc"] == 2 and "block 'J1' (Inertia): parameter J = -1 is out of range" in bad["err"], bad
    assert topo["rc"] == 2 and "--set J: a system file takes BLOCK.PARAM=VALUE only" in topo["err"], topo
    assert ok["rc"] == 0, ok
    assert "c = 20000.0" in (tmp_path / "ok" / "system.toml").read_text()


@pytest.mark.parametrize("engine", ["compiled", "fmpy"])
def test_a_full_disk_under_a_failed_run_keeps_the_run_s_own_error(engine, fmu_dir, tmp_path, overflow_system):
    """The rows' table on a full disk (results.npy is /dev/full: its writes fail when it is closed,
    after the run has already stopped on its own error): the RunFailed still says what stopped the
    run, where and when, and the writer's error beside it; it was an OSError that took its place."""
    from systems.engines.protocol import RunFailed
    from systems.engines.run import run

    (tmp_path / "results.npy").symlink_to("/dev/full")
    with pytest.raises(RunFailed) as e:
        run(overflow_system, engine, fmu_dir=fmu_dir, csv_path=tmp_path / "results.csv")
    text = str(e.value)
    assert "block 'src'" in text and "t = 1.798 s" in text and "inf" in text, text
    assert "failed too" in text and "No space left on device" in text, text
