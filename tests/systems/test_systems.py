"""Systems layer: descriptions and their validation, TOML files, block swapping, failures, the CLI."""
from __future__ import annotations

import json
import subprocess
import sys
import zipfile

import numpy as np
import pytest

from systems.results import Results
from systems.engines.cosim import run_cosim
from systems.engines.protocol import RunFailed
from systems.model import System, SystemError_
from systems.topologies import driveline
from tests.support.paths import REPO



# -- validation -------------------------------------------------------------------------------
def _problems(system, fmu_dir=None):
    with pytest.raises(SystemError_) as info:
        system.validate(fmu_dir)
    return "\n".join(info.value.problems)


def test_validation_names_every_problem(pair_system):
    s = pair_system()
    s.connections += [pair_system().connections[0].parse("J1.phi -> spring.phi_a"),   # fed twice
                      s.connections[0].parse("J1.w -> nowhere.tau_a"),                # unknown block
                      s.connections[0].parse("J1.omega -> spring.w_b"),               # unknown port
                      s.connections[0].parse("spring.tau -> J2.phi")]                 # into an output
    s.blocks["J1"].params["J"] = -1.0
    s.blocks["J2"].params["mass"] = 1.0
    s.record.append("J9.w")
    text = _problems(s)
    for expected in ["spring.phi_a is fed twice", "unknown block 'nowhere'", "has no port 'omega'",
                     "J2.phi is an output, not an input", "parameter J = -1.0 is out of range",
                     "unknown parameter 'mass'", "record 'J9.w'"]:
        assert expected in text, (expected, text)


def test_validation_catches_a_unit_mismatch(pair_system):
    s = pair_system()
    s.connections = [c for c in s.connections if str(c) != "src.tau -> J1.tau_b"]
    s.connections.append(s.connections[0].parse("J2.w -> J1.tau_b"))
    assert "unit mismatch, rad/s -> N.m" in _problems(s)


def test_unconnected_input_without_default(tmp_path, foreign_fmu, pair_system):
    """A foreign FMU whose input has no start value must be connected."""
    with zipfile.ZipFile(foreign_fmu) as z:
        files = {n: z.read(n) for n in z.namelist()}
    md = files["modelDescription.xml"].decode()
    head, sep, tail = md.partition('name="speedB"')
    files["modelDescription.xml"] = (head + sep + tail.replace('start="0"', "", 1)
                                     .replace('start="0.0"', "", 1)).encode()
    broken = tmp_path / "NoStart.fmu"
    with zipfile.ZipFile(broken, "w") as z:
        for n, data in files.items():
            z.writestr(n, data)
    s = pair_system(spring={"type": "SpringDamper", "fmu": str(broken), "params": {"c": 4e4},
                            "map": {"c": "stiffness", "d": "damping", "phi_rel0": "angleOffset", "phi_a": "angleA",
                                    "w_a": "speedA", "phi_b": "angleB", "w_b": "speedB", "tau_a": "torqueA",
                                    "tau_b": "torqueB", "tau": "springTorque"}})
    s.connections = [c for c in s.connections if c.input != "w_b"]
    assert "input spring.w_b is not connected and has no default" in _problems(s)


# -- files ------------------------------------------------------------------------------------
def test_toml_round_trip_and_hand_edit(tmp_path, fmu_dir):
    s = driveline.build(stop=0.02)
    path = s.to_toml(tmp_path / "driveline.toml")
    back = System.from_toml(path)
    assert back.to_dict() == s.to_dict()
    a, b = run_cosim(s, fmu_dir), run_cosim(back, fmu_dir)
    for n in a.names:
        np.testing.assert_array_equal(a[n], b[n])
    # a user edits the file without code: a stiffer idle stage
    text = path.read_text().replace(f"k1 = {s.blocks['clutch'].params['k1']!r}", "k1 = 20.0")
    assert "k1 = 20.0" in text
    path.write_text(text)
    edited = System.from_toml(path)
    assert edited.blocks["clutch"].params["k1"] == 20.0


# -- swapping a block for another tool's FMU ---------------------------------------------------
def test_swap_spring_for_a_foreign_c_fmu(fmu_dir, foreign_fmu, pair_system):
    ours = run_cosim(pair_system(), fmu_dir)
    swapped_system = pair_system(spring={
        "type": "SpringDamper", "fmu": str(foreign_fmu), "params": {"c": 4e4, "d": 0.3},
        "map": {"c": "stiffness", "d": "damping", "phi_rel0": "angleOffset", "phi_a": "angleA", "w_a": "speedA",
                "phi_b": "angleB", "w_b": "speedB", "tau_a": "torqueA", "tau_b": "torqueB", "tau": "springTorque"}})
    theirs = run_cosim(swapped_system, fmu_dir)
    for n in ours.names:
        # same equations, same order of operations: equal to rounding
        np.testing.assert_allclose(theirs[n], ours[n], rtol=1e-12, atol=1e-15, err_msg=n)
    # the bonds come from the SpringDamper's declarations, whatever its FMU calls the variables
    bonds = [[b["bond"] for b in r.meta["bonds"]] for r in (ours, theirs)]
    assert bonds[0] == bonds[1] == ["spring.tau_a -> J1", "spring.tau_b -> J2"]


# -- failures ---------------------------------------------------------------------------------
def test_a_failing_block_stops_the_run_and_keeps_the_results(tmp_path, fmu_dir, overflow_system):
    """w = dwdt t of a speed source overflows to inf past t = 1.797e308 / 1e308 = 1.797 s."""
    s = overflow_system
    csv = tmp_path / "results.csv"
    with pytest.raises(RunFailed) as info:
        run_cosim(s, fmu_dir, csv_path=csv)
    msg = str(info.value)
    assert "block 'src'" in msg and "output w = inf" in msg and "t = 1.798" in msg, msg
    on_disk = Results.read(csv)
    assert on_disk.time[-1] == pytest.approx(1.79, abs=1e-9)
    assert on_disk.units["src.w"] == "rad/s"
    np.testing.assert_allclose(on_disk["src.w"], 1e308 * on_disk.time, rtol=1e-12)


# -- the command line, as a user runs it -------------------------------------------------------
@pytest.mark.slow
def test_cli_writes_a_run_folder(tmp_path, fmu_dir):
    out = tmp_path / "run"
    proc = subprocess.run([sys.executable, "-m", "systems", "driveline", "--stop", "0.05", "--set", "gear=4",
                           "--set", "clutch.H1=0.2", "--out", str(out), "--fmus", str(fmu_dir), "--no-progress",
                           "--export-ssp", str(out / "d.ssp"), "--export-fmu", str(out / "d.fmu")],
                          capture_output=True, text=True, timeout=600, cwd=REPO)
    assert proc.returncode == 0, proc.stderr
    assert "RI" in proc.stdout
    for f in ("results.csv", "metrics.json", "system.toml", "time_histories.png", "dte.png", "phase.png",
              "spectrum.png"):
        assert (out / f).stat().st_size > 0, f
    summary = json.loads((out / "metrics.json").read_text())
    assert np.isfinite(summary["metrics"]["RI"]) and summary["energy_residuals"]
    ran = System.from_toml(out / "system.toml")
    assert ran.blocks["clutch"].params["H1"] == 0.2 and ran.blocks["mesh"].params["cai_pair"] == 4
    res = Results.read(out / "results.csv")
    assert res.time[-1] == pytest.approx(0.05) and res.units["mesh.x"] == "m"
    # how the numbers were made: engine, step, sampling, the metrics' window, the software
    prov = summary["provenance"]
    assert prov["engine"] == summary["engine"] == "compiled" and prov["step_s"] == 5e-6
    assert prov["sampling_s"]["gear.a"] == 1e-4 and set(prov["sampling_s"]) == set(res.names)
    steady = res.time[res.time >= 0.025]  # t_settle 1 s is past the run's middle: its second half
    assert prov["metrics_window_s"] == [steady[0], steady[-1]] and prov["samples_in_window"] == len(steady)
    git = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, cwd=REPO).stdout.strip()
    assert prov["software"]["git"].split("+")[0] == git and prov["software"]["python"] == sys.version.split()[0]
    from fmpy.validation import validate_fmu

    from systems.exchange.ssp import validate_ssp

    validate_ssp(out / "d.ssp")
    assert validate_fmu(str(out / "d.fmu")) == []


def test_cli_rejects_an_unknown_parameter(fmu_dir, tmp_path):
    proc = subprocess.run([sys.executable, "-m", "systems", "driveline", "--set", "gearz=4", "--out",
                           str(tmp_path / "r"), "--fmus", str(fmu_dir)], capture_output=True, text=True, cwd=REPO)
    assert proc.returncode != 0 and "unknown parameter(s) gearz" in proc.stderr


def test_cli_reports_an_invalid_system_before_anything_runs(tmp_path):
    """A parameter out of range: exit status 2 and one line naming system, block, type and
    parameter; no run folder, and no FMU built (the FMU folder does not even exist)."""
    fmus, out = tmp_path / "no_fmus_here", tmp_path / "run"

    def run(*sets):
        args = [a for s in sets for a in ("--set", s)]
        return subprocess.run([sys.executable, "-m", "systems", "driveline", *args, "--out", str(out), "--fmus",
                               str(fmus), "--no-progress"], capture_output=True, text=True, cwd=REPO, timeout=120)

    proc = run("clutch.H1=-1")
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.splitlines() == [
        "error: system 'driveline': block 'clutch' (Clutch): parameter H1 = -1 is out of range; allowed: "
        "[0.0, +inf) N.m"], proc.stderr
    proc = run("clutch.H1=-1", "mesh.b=-1e-4")
    lines = proc.stderr.splitlines()
    assert proc.returncode == 2 and len(lines) == 2, proc.stderr
    assert all(line.startswith("error: system 'driveline': block '") for line in lines)
    assert "block 'mesh' (GearMesh): parameter b = -0.0001 is out of range" in lines[1]
    # a rule between two parameters, each in its own range: the clutch's H2 >= H1 (seed 004)
    proc = run("H1=2.0")
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.splitlines() == [
        "error: system 'driveline': block 'clutch' (Clutch): parameter H2 = 1.0 is out of range given H1 = 2.0; "
        "allowed: H2 >= H1 (seed 004: the drive-stage hysteresis is at least the idle-stage one)"], proc.stderr
    assert not fmus.exists() and not out.exists()


@pytest.mark.slow
def test_a_block_parameter_set_on_the_command_line_reaches_metrics_and_plots(tmp_path, fmu_dir):
    """run driveline --set mesh.b=2e-4: the mesh block owns b, so fraction_separated counts the
    2e-4 gap and the DTE and phase plots draw x from the drive flank at b/2 = 1e-4 m."""
    from systems import topologies
    from systems.commands import run as cli
    from systems.analysis.plots import make_plots

    out = tmp_path / "run"
    assert cli.main(["driveline", "--set", "mesh.b=2e-4", "--stop", "0.05", "--no-progress", "--out", str(out),
                     "--fmus", str(fmu_dir)]) == 0
    system = cli.make_system("driveline", ["mesh.b=2e-4"], stop=0.05)
    assert system.param("mesh", "b") == 2e-4 and "backlash" not in system.info
    res = Results.read(out / "results.csv")
    x = res["mesh.x"][res.time >= 0.5 * res.time[-1]]  # the metrics' window of a run shorter than t_settle
    by_hand = float(((x > -1e-4) & (x < 1e-4)).mean())
    assert by_hand != float(((x > -0.5e-4) & (x < 0.5e-4)).mean())  # the default 1e-4 gap would count otherwise
    summary = json.loads((out / "metrics.json").read_text())
    assert summary["metrics"]["fraction_separated"] == by_hand
    ran = System.from_toml(out / "system.toml")
    mod = topologies.get("driveline")
    drawn = make_plots(res, ran, tmp_path / "again", "steady", mod.PLOTS)
    np.testing.assert_array_equal(drawn["dte"]["data"]["mesh.x"][1], 1e6 * (x - 1e-4))
    np.testing.assert_array_equal(drawn["phase"]["data"]["mesh.x"][0], 1e6 * (x - 1e-4))


def test_rattle_index_of_signals_with_a_known_rms_ratio():
    """Seed 004 eq. (8) on synthetic accelerations: a gear signal 3x the flywheel's RMS (other
    frequencies, whole periods) gives RI = 3, and its batch-means interval holds 3 and is tight;
    a gear that rattles in half of the window only gives a wide interval around sqrt(1/2) 3."""
    from systems.analysis.metrics import rattle_index, rattle_index_interval

    t = np.arange(0, 1.0, 1e-4)
    fly = np.sin(2 * np.pi * 20 * t)  # two periods in each of the ten batches
    gear = 3 * np.sin(2 * np.pi * 500 * t)
    assert rattle_index(gear, fly) == pytest.approx(3.0, rel=1e-12)
    lo, hi, ris = rattle_index_interval(gear, fly)
    assert lo == pytest.approx(3.0, rel=1e-9) and hi == pytest.approx(3.0, rel=1e-9) and len(ris) == 10
    half = np.where(t < 0.5, gear, 0.0)
    assert rattle_index(half, fly) == pytest.approx(3.0 / np.sqrt(2), rel=1e-12)
    lo, hi, _ = rattle_index_interval(half, fly)
    assert lo < 3.0 / np.sqrt(2) < hi and hi - lo > 1.0
    # by hand: five batches at RI^2 = 9 and five at 0 (mean 4.5, sd sqrt(22.5)), and Student's
    # t(0.975, 9 degrees of freedom) = 2.262157 from a printed table
    half_width = 2.262157 * np.sqrt(22.5) / np.sqrt(10)
    assert lo == pytest.approx(np.sqrt(4.5 - half_width), rel=1e-5)
    assert hi == pytest.approx(np.sqrt(4.5 + half_width), rel=1e-5)
