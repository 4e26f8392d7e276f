"""SSP import confined to its archive, each hostile archive tried in a child process (a hang or a
crash there fails the test, not the session): a component source outside the archive (absolute
or ../), two components of one name, a symlink member, too many members, more bytes than the
limit (counted as written, not from the headers), a device instead of a file, not a zip."""
from __future__ import annotations

import json
import stat
import subprocess
import sys
import textwrap
import zipfile
from pathlib import Path

from tests.support.robustness import REPO

SCRIPT = textwrap.dedent('''
    import json, sys
    from systems.exchange import ssp
    ssp.MAX_BYTES = int(sys.argv[2])   # a small limit, so the bomb costs nothing to make
    out = []
    for path in json.loads(sys.argv[1]):
        try:
            system = ssp.import_ssp(path, path + ".unpacked")
            out.append(["ok", sorted(system.blocks)])
        except ssp.SspError as e:
            out.append(["SspError", str(e)])
        except Exception as e:
            out.append([type(e).__name__, str(e)])
    print(json.dumps(out))
''')


def _rewrite(src, dst, ssd=lambda x: x, extra=()):
    with zipfile.ZipFile(src) as z, zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED) as out:
        for n in z.namelist():
            data = z.read(n)
            out.writestr(n, ssd(data.decode()).encode() if n == "SystemStructure.ssd" else data)
        for info, data in extra:
            out.writestr(info, data)
    return str(dst)


def test_hostile_archives_are_refused(tmp_path, fmu_dir, pair_system):
    from systems.exchange.ssp import export_ssp

    good = export_ssp(pair_system(), fmu_dir, tmp_path / "pair.ssp")
    (tmp_path / "outside.fmu").write_bytes((fmu_dir / "Inertia.fmu").read_bytes())
    src = 'source="resources/J1.fmu"'  # J1 has parameters: its own copy of Inertia.fmu
    link = zipfile.ZipInfo("resources/link.fmu")
    link.external_attr = (stat.S_IFLNK | 0o777) << 16
    first_component = lambda x: x[x.index("<ssd:Component "):x.index("</ssd:Component>") + len("</ssd:Component>")]
    cases = {
        "good": (str(good), "ok"),
        "absolute source": (_rewrite(good, tmp_path / "abs.ssp", lambda x: x.replace(
            src, f'source="{fmu_dir}/Inertia.fmu"', 1)), "is outside the archive (absolute)"),
        "../ source": (_rewrite(good, tmp_path / "up.ssp", lambda x: x.replace(src, 'source="../outside.fmu"', 1)),
                       "source '../outside.fmu' is outside the archive"),
        "duplicate name": (_rewrite(good, tmp_path / "dup.ssp", lambda x: x.replace(
            first_component(x), first_component(x) * 2, 1)), "two components named 'J1'"),
        "symlink member": (_rewrite(good, tmp_path / "link.ssp", extra=[(link, "/etc/passwd")]),
                           "member 'resources/link.fmu' is not a regular file"),
        "too many members": (_rewrite(good, tmp_path / "many.ssp", extra=[(f"x/{i}", "") for i in range(1001)]),
                             "more than the 1000 an archive may hold"),
        "bomb": (_rewrite(good, tmp_path / "bomb.ssp", extra=[("resources/zeros.bin", "\0" * (4 << 20))]),
                 "unpacks to more than 3000000 bytes"),
        "device": ("/dev/zero", "'/dev/zero' is not a regular file"),
        "missing": (str(tmp_path / "missing.ssp"), "does not exist"),
    }
    # a hand-edited or foreign SystemStructure.ssd: each a one-line SspError naming what is wrong
    edits = {
        "unknown element": (lambda x: x.replace('endElement="spring" endConnector="phi_a"',
                                                'endElement="sprung" endConnector="phi_a"', 1),
                            "connection J1.phi -> sprung.phi_a: no component 'sprung'"),
        "parameter not a number": (lambda x: x.replace('<ssv:Real value="0.002"', '<ssv:Real value="abc"', 1),
                                   "component 'J1': parameter 'J' = 'abc' is not a Real value"),
        "bad JSON annotation": (lambda x: x.replace('<system>{"step"', '<system>{step', 1), "is not valid JSON"),
        "step as a string": (lambda x: x.replace('"step": 1e-05', '"step": "1e-5"', 1),
                             "step = '1e-5' must be a number > 0 [s]"),
        "step negative": (lambda x: x.replace('"step": 1e-05', '"step": -1.0', 1),
                          "step = -1.0 must be a number > 0 [s]"),
        "annotation not an object": (lambda x: x.replace('<system>{"step": 1e-05,', '<system>[{"step": 1e-05,', 1)
                                     .replace('"swapped": {}}</system>', '"swapped": {}}]</system>', 1),
                                     "must be a JSON object"),
        "not XML": (lambda x: x.replace("<ssd:System ", "<ssd:System <", 1), "SystemStructure.ssd is not XML"),
    }
    for name, (edit, expected) in edits.items():
        cases[name] = (_rewrite(good, tmp_path / f"{name.replace(' ', '_')}.ssp", edit), expected)
    (tmp_path / "junk.ssp").write_text("not a zip")
    cases["junk"] = (str(tmp_path / "junk.ssp"), "is not an SSP archive (zip)")
    paths = [p for p, _ in cases.values()]
    proc = subprocess.run([sys.executable, "-c", SCRIPT, json.dumps(paths), str(3_000_000)], capture_output=True,
                          text=True, timeout=120, cwd=REPO)
    assert proc.returncode == 0, proc.stderr
    for (name, (_, expected)), (kind, text) in zip(cases.items(), json.loads(proc.stdout.splitlines()[-1])):
        if expected == "ok":
            assert kind == "ok" and text == ["J1", "J2", "spring", "src"], (name, kind, text)
        else:
            assert kind == "SspError" and expected in text, (name, kind, text)
            assert "\n" not in text, (name, text)  # one line
    assert not (tmp_path / "outside.unpacked").exists() and not (tmp_path.parent / "outside.fmu.unpacked").exists()
    # a refused archive leaves nothing unpacked (the bomb's first megabytes included); the good one stays
    for name, (p, expected) in cases.items():
        if p.startswith(str(tmp_path)):
            assert Path(p + ".unpacked").exists() == (expected == "ok"), name
