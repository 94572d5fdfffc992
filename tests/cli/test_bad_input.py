"""Bad input, as a hostile new user gives it: every case ends with its documented exit
status (2: bad input), one line on stderr (``wearsim: error: ...``) that names the file or
option, leaves no file behind (nor changes one), and takes less than 10 s.

The expected values are the README's "Errors and exit codes": they are rules, not
results of wearsim, so each case states the rule it checks in its id.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import h5py
import numpy as np
import pytest
from reference_data import REPO_ROOT

from wearsim.cli import main
from wearsim.conventions import GROUPS, WHEEL_IDS

CASES = REPO_ROOT / "cases"
TANGENT = CASES / "tangent.yaml"
GOOD = f"extends: {TANGENT}\nname: good\n"


def _profile_csv(rows: int = 30, header: str = "y_mm,z_mm", extra: str = "",
                 kind: str = "wheel") -> str:
    y = np.linspace(-40.0, 40.0, rows)
    body = "".join(f"{v:.3f},{0.001 * v * v:.4f}{extra}\n" for v in y)
    return f"# kind: {kind}\n{header}\n{body}"


def _run_file(path: Path, steps: int, distance: float = 280.0) -> None:
    """A minimal run file in the layout of wearsim.results.runfile (steps of equal wear)."""
    y = np.linspace(-0.04, 0.04, 81)
    depth = 1e-6 * np.exp(-(y / 0.01) ** 2)
    with h5py.File(path, "w") as f:
        f.attrs["format"] = "wearsim-run-1"
        f.attrs["wear_model"] = "jendel"
        f.create_group("parameters").attrs["track.radius"] = 500.0
        f.create_group("steps")
        for i in range(1, steps + 1):
            g = f.create_group(f"steps/{i:04d}")
            g.attrs.update(distance=distance, complete=True)
            w = g.create_group("wear")
            w["y"] = y
            for gr in GROUPS:
                w[f"depth_{gr}"] = depth
                w.attrs[f"volume_{gr}"] = 1e-9
            for wheel in WHEEL_IDS:
                w[f"wheels/{wheel}"] = depth
                w[f"wheels/{wheel}"].attrs["volume"] = 1e-9


CONTACT = ["contact", "--N", "1e5", "--a", "6e-3", "--b", "5e-3"]
CONTACT_CSV = "N,a,b,E,nu,mu,creep_x,creep_y,spin\n1e5,6e-3,5e-3,210e9,0.28,0.3,1e-3,0,0\n"

# (id, files to write {name: text or callable(path)}, arguments, text expected in the message)
BAD = [
    # ---- case files
    ("case-missing", {}, ["geometry", "nosuch.yaml"], "nosuch.yaml"),
    ("case-is-a-folder", {"d/x": ""}, ["geometry", "d"], "d"),
    ("case-invalid-yaml", {"c.yaml": "track: [1, 2\n"}, ["geometry", "c.yaml"], "invalid YAML"),
    ("case-duplicate-key", {"c.yaml": GOOD + "wear:\n  m: 8\n  m: 9\n"},
     ["geometry", "c.yaml"], "given twice"),
    ("case-duplicate-section", {"c.yaml": GOOD + "wear: {m: 8}\nwear: {m: 9}\n"},
     ["geometry", "c.yaml"], "given twice"),
    ("case-a-list", {"c.yaml": "- 1\n- 2\n"}, ["geometry", "c.yaml"], "mapping"),
    ("case-not-utf8", {"c.yaml": b"\xff\xfe\x00bad"}, ["geometry", "c.yaml"], "c.yaml"),
    ("case-unknown-section", {"c.yaml": GOOD + "trak: {radius: 500}\n"},
     ["geometry", "c.yaml"], "unknown section 'trak'"),
    ("case-unknown-field", {"c.yaml": GOOD + "track: {radiu: 500}\n"},
     ["geometry", "c.yaml"], "track.radiu"),
    ("case-wrong-type", {"c.yaml": GOOD + "wear: {m: many}\n"}, ["geometry", "c.yaml"],
     "wear.m"),
    ("case-out-of-bounds", {"c.yaml": GOOD + "track: {radius: 10}\n"},
     ["geometry", "c.yaml"], "track.radius"),
    ("case-cant-on-tangent", {"c.yaml": GOOD + "track: {cant: 0.1}\n"},
     ["geometry", "c.yaml"], "track.cant"),
    ("case-nan", {"c.yaml": GOOD + "contact: {friction: .nan}\n"}, ["geometry", "c.yaml"],
     "contact.friction"),
    ("case-name-a-path", {"c.yaml": f"extends: {TANGENT}\nname: ../x\n"},
     ["run", "c.yaml", "--quiet"], "field 'name'"),
    ("case-name-not-text", {"c.yaml": f"extends: {TANGENT}\nname: 5\n"},
     ["geometry", "c.yaml"], "field 'name'"),
    ("case-bad-inclination", {"c.yaml": GOOD + "profiles: {rail_inclination: steep}\n"},
     ["geometry", "c.yaml"], "rail_inclination"),
    ("case-output-step", {"c.yaml": GOOD + "simulation: {output_step: 0.0007}\n"},
     ["run", "c.yaml", "--quiet"], "output_step"),
    ("case-band-not-built", {"c.yaml": GOOD + "wear: {band: 0.03}\n"},
     ["run", "c.yaml", "--quiet"], "wear.band"),
    ("case-kp-rail-wear", {"c.yaml": GOOD + "contact: {normal: kp}\nwear: {rail: true}\n"},
     ["run", "c.yaml", "--quiet"], "wear.rail"),
    ("case-two-spins", {"c.yaml": GOOD + "simulation: {spin: [{wheelset: 1}, {wheelset: 1}]}\n"},
     ["run", "c.yaml", "--quiet"], "given twice"),
    # ---- extends
    ("extends-missing", {"c.yaml": "extends: nosuch.yaml\n"}, ["geometry", "c.yaml"],
     "field 'extends'"),
    ("extends-a-folder", {"sub/c.yaml": "extends: ..\n"}, ["geometry", "sub/c.yaml"],
     "field 'extends'"),
    ("extends-not-text", {"c.yaml": "extends: [a, b]\n"}, ["geometry", "c.yaml"],
     "field 'extends'"),
    ("extends-loop", {"a.yaml": "extends: b.yaml\n", "b.yaml": "extends: a.yaml\n"},
     ["geometry", "a.yaml"], "loop"),
    ("extends-a-vehicle-file", {"c.yaml": f"extends: {CASES / 'coach.yaml'}\n"},
     ["geometry", "c.yaml"], "coach.yaml"),
    # ---- sizes refused up front
    ("size-dy-step-tiny", {}, ["geometry", str(TANGENT), "--set", "geometry.dy_step=1e-9"],
     "geometry.dy_step"),
    ("size-positions", {}, ["geometry", str(TANGENT), "--set", "geometry.dy_step=2e-6"],
     "geometry positions"),
    ("size-time-steps", {}, ["run", str(TANGENT), "--set", "simulation.time_step=1e-6",
                             "--set", "simulation.output_step=0.01"], "time steps"),
    ("size-dynamics-cells", {}, ["run", str(TANGENT), "--set", "contact.m=400", "--set",
                                 "contact.n=400"], "dynamics cells"),
    ("size-stat2", {}, ["run", str(TANGENT), "--set", "wear.Nintx=10000", "--set",
                        "wear.Ninty=10000"], "Stat2 intervals"),
    ("size-irregularity-wavelength", {}, ["run", str(TANGENT), "--set",
                                          "track.irregularities.wavelength_max=1e9"],
     "wavelength_max"),
    ("size-wear-cells", {}, ["run", str(TANGENT), "--set", "wear.m=400", "--set", "wear.n=400"],
     "wear cells"),
    ("size-profile-step", {}, ["geometry", str(TANGENT), "--set", "geometry.profile_step=1e-7"],
     "geometry.profile_step"),
    # ---- --set
    ("set-no-equals", {}, ["geometry", str(TANGENT), "--set", "wear.m"], "--set"),
    ("set-no-field", {}, ["geometry", str(TANGENT), "--set", "wear=3"], "--set"),
    ("set-empty-part", {}, ["geometry", str(TANGENT), "--set", "wear..m=3"], "--set"),
    ("set-unknown-section", {}, ["geometry", str(TANGENT), "--set", "nosuchsection.key=1"],
     "(--set)"),
    ("set-section-index-on-one", {}, ["geometry", str(TANGENT), "--set", "track.1.radius=600"],
     "(--set)"),
    ("set-unknown-field", {}, ["geometry", str(TANGENT), "--set", "wear.mm=3"], "(--set)"),
    ("set-not-a-number", {}, ["geometry", str(TANGENT), "--set", "wear.m=abc"], "(--set)"),
    ("set-zero", {}, ["geometry", str(TANGENT), "--set", "wear.m=0"], "(--set)"),
    ("set-negative-radius", {}, ["geometry", str(TANGENT), "--set", "track.radius=-5"],
     "(--set)"),
    ("set-unknown-model", {}, ["run", str(TANGENT), "--set", "wear.model=foo"], "(--set)"),
    ("set-zero-steps", {}, ["run", str(TANGENT), "--set", "run.steps=0"], "(--set)"),
    ("set-section-index-too-big", {"c.yaml": GOOD.replace("name: good", "name: two") +
                                   "track:\n- {network_length: 1}\n- {network_length: 1}\n"},
     ["geometry", "c.yaml", "--set", "track.5.radius=600"], "--set"),
    # ---- profiles
    ("profile-missing", {}, ["geometry", str(TANGENT), "--set", "profiles.wheel=nosuch.csv"],
     "profiles.wheel"),
    ("profile-extra-column", {"w.csv": _profile_csv(header="y_mm,z_mm,q", extra=",1"),
                              "c.yaml": GOOD + "profiles: {wheel: w.csv}\n"},
     ["geometry", "c.yaml"], "extra column"),
    ("profile-extra-value", {"w.csv": _profile_csv(extra=",1"),
                             "c.yaml": GOOD + "profiles: {wheel: w.csv}\n"},
     ["geometry", "c.yaml"], "w.csv"),
    ("profile-not-numeric", {"w.csv": _profile_csv().replace("0.000,", "zero,"),
                             "c.yaml": GOOD + "profiles: {wheel: w.csv}\n"},
     ["geometry", "c.yaml"], "w.csv"),
    ("profile-too-few-points", {"w.csv": _profile_csv(rows=5),
                                "c.yaml": GOOD + "profiles: {wheel: w.csv}\n"},
     ["geometry", "c.yaml"], "w.csv"),
    ("profile-bad-header", {"w.csv": _profile_csv(header="y,z"),
                            "c.yaml": GOOD + "profiles: {wheel: w.csv}\n"},
     ["geometry", "c.yaml"], "y_mm,z_mm"),
    ("profile-unknown-extension", {"w.txt": _profile_csv(),
                                   "c.yaml": GOOD + "profiles: {wheel: w.txt}\n"},
     ["geometry", "c.yaml"], "w.txt"),
    ("profile-rail-as-wheel", {"r.csv": _profile_csv(kind="rail"),
                               "c.yaml": GOOD + "profiles: {wheel: r.csv}\n"},
     ["geometry", "c.yaml"], "r.csv"),
    ("profile-steps-back", {"w.csv": _profile_csv().replace("40.000,", "-39.000,"),
                            "c.yaml": GOOD + "profiles: {wheel: w.csv}\n"},
     ["geometry", "c.yaml"], "w.csv"),
    ("vehicle-missing", {"c.yaml": GOOD + "vehicle: {file: nosuch.yaml}\n"},
     ["run", "c.yaml", "--quiet"], "nosuch.yaml"),
    ("vehicle-other-radius", {"c.yaml": GOOD + "profiles: {nominal_radius: 0.45}\n"},
     ["run", "c.yaml", "--quiet"], "nominal_radius"),
    # ---- contact
    ("contact-no-force", {}, ["contact", "--a", "6e-3", "--b", "5e-3"], "--N"),
    ("contact-negative-force", {}, ["contact", "--N", "-1", "--a", "6e-3", "--b", "5e-3"],
     "--N"),
    ("contact-axes-and-curvatures", {}, [*CONTACT, "--A", "1", "--B", "2"], "--a"),
    ("contact-ratio-outside-kalker", {}, ["contact", "--N", "1e5", "--a", "6e3", "--b",
                                          "6e-6"], "Kalker"),
    ("contact-nu", {}, [*CONTACT, "--nu", "0.7"], "--nu"),
    ("contact-method", {}, [*CONTACT, "--method", "foo"], "--method"),
    ("contact-option-with-input", {"in.csv": CONTACT_CSV},
     ["contact", "--input", "in.csv", "--N", "1e5"], "--N"),
    ("contact-input-missing", {}, ["contact", "--input", "nosuch.csv"], "nosuch.csv"),
    ("contact-input-missing-column", {"in.csv": "N,a,b\n1,2,3\n"},
     ["contact", "--input", "in.csv"], "missing column"),
    ("contact-input-unknown-column", {"in.csv": CONTACT_CSV.replace("spin\n", "spin,x\n")
                                      .replace(",0\n", ",0,1\n")},
     ["contact", "--input", "in.csv"], "unknown column 'x'"),
    ("contact-input-not-numeric", {"in.csv": CONTACT_CSV.replace("1e5,", "lots,")},
     ["contact", "--input", "in.csv"], "line 2"),
    ("contact-input-short-row", {"in.csv": CONTACT_CSV + "1e5,6e-3\n"},
     ["contact", "--input", "in.csv"], "line 3"),
    ("contact-input-empty", {"in.csv": ""}, ["contact", "--input", "in.csv"], "in.csv"),
    ("contact-cells-is-input", {"in.csv": CONTACT_CSV.replace("spin\n", "spin,V\n")
                                .replace(",0\n", ",0,30\n")},
     ["contact", "--input", "in.csv", "--cells", "in.csv", "--force"], "input"),
    ("contact-cells-exists", {"cells.csv": "keep me\n"},
     [*CONTACT, "--V", "30", "--cells", "cells.csv"], "exists"),
    ("contact-cells-without-speed", {}, [*CONTACT, "--cells", "cells.csv"], "--V"),
    ("contact-cells-not-csv", {}, [*CONTACT, "--V", "30", "--cells", "cells.txt"], ".csv"),
    # ---- outputs and result files
    ("run-output-not-h5", {}, ["run", str(TANGENT), "-o", "out.yaml"], ".h5"),
    ("run-output-is-the-case", {"c.yaml": GOOD},
     ["run", "c.yaml", "-o", "c.yaml", "--force"], "c.yaml"),
    ("run-output-is-an-input-h5", {"w.h5": "x", "c.yaml": GOOD + "vehicle: {file: w.h5}\n"},
     ["run", "c.yaml", "-o", "w.h5", "--force"], "input"),
    ("run-output-exists", {"out.h5": "keep me"}, ["run", str(TANGENT), "-o", "out.h5"],
     "exists"),
    ("run-output-folder-missing", {}, ["run", str(TANGENT), "-o", "nodir/out.h5"], "nodir"),
    ("run-output-is-a-folder", {"out.h5/x": ""}, ["run", str(TANGENT), "-o", "out.h5"],
     "out.h5"),
    ("run-resume-not-hdf5", {"out.h5": "not hdf5"},
     ["run", str(TANGENT), "-o", "out.h5", "--resume"], "out.h5"),
    ("run-resume-other-settings", {"out.h5": lambda p: _run_file(p, 1)},
     ["run", str(TANGENT), "-o", "out.h5", "--resume"], "out.h5"),
    ("geometry-output-format", {}, ["geometry", str(TANGENT), "-o", "t.txt"], ".csv"),
    ("geometry-output-is-the-case", {"c.yaml": GOOD},
     ["geometry", "c.yaml", "-o", "c.yaml", "--force"], "c.yaml"),
    ("simulate-output-format", {}, ["simulate", str(TANGENT), "-o", "t.csv"], ".h5"),
    ("compare-missing-file", {}, ["compare", "a.h5", "b.h5"], "a.h5"),
    ("compare-not-hdf5", {"a.h5": "text", "b.h5": "text"}, ["compare", "a.h5", "b.h5"],
     "a.h5"),
    ("compare-no-steps", {"a.h5": lambda p: _run_file(p, 0), "b.h5": lambda p: _run_file(p, 1)},
     ["compare", "a.h5", "b.h5"], "no completed wear steps"),
    ("compare-different-steps", {"a.h5": lambda p: _run_file(p, 1),
                                 "b.h5": lambda p: _run_file(p, 2)},
     ["compare", "a.h5", "b.h5"], "different distances"),
    ("compare-report-exists", {"a.h5": lambda p: _run_file(p, 1),
                               "b.h5": lambda p: _run_file(p, 1), "compare.txt": "keep"},
     ["compare", "a.h5", "b.h5"], "compare.txt"),
    ("compare-same-model", {}, ["compare", "jendel", "jendel", str(TANGENT)], "jendel"),
    ("compare-set-on-files", {"a.h5": "x", "b.h5": "x"},
     ["compare", "a.h5", "b.h5", "--set", "wear.m=3"], "--set"),
    ("compare-bad-arguments", {}, ["compare", "a.txt"], "arguments"),
    ("plot-missing", {}, ["plot", "nosuch.h5"], "nosuch.h5"),
    ("plot-not-hdf5", {"x.h5": "text"}, ["plot", "x.h5"], "x.h5"),
    ("sweep-bad-value", {}, ["sweep", str(TANGENT), "--set", "wear.m=8,x", "-o", "sw"],
     "wear.m"),
    ("sweep-key-twice", {}, ["sweep", str(TANGENT), "--set", "wear.m=8,9", "--set",
                             "wear.m=10", "-o", "sw"], "twice"),
    ("sweep-empty-value", {}, ["sweep", str(TANGENT), "--set", "wear.m=8,,9", "-o", "sw"],
     "empty value"),
    # ---- the command line itself
    ("cli-unknown-command", {}, ["nosuch"], "nosuch"),
    ("cli-unknown-option", {}, ["run", str(TANGENT), "--nosuch"], "--nosuch"),
    ("cli-bad-integer", {}, ["sweep", str(TANGENT), "--workers", "zero", "-o", "sw"],
     "--workers"),
]


def _write(root: Path, files: dict) -> None:
    for name, content in files.items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        if name.endswith("/x") and content == "":
            continue  # a folder
        if callable(content):
            content(path)
        elif isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_text(content)


def _snapshot(root: Path) -> dict[str, bytes | None]:
    out = {}
    for dirpath, dirs, files in os.walk(root):
        for d in dirs:
            out[os.path.relpath(os.path.join(dirpath, d), root) + "/"] = None
        for f in files:
            p = Path(dirpath, f)
            out[str(p.relative_to(root))] = p.read_bytes()
    return out


@pytest.fixture(scope="module", autouse=True)
def _imported():
    """Load the numerical modules once (numba start-up, seconds on a busy machine), so
    that the 10 s bound measures the handling of the input, not the first import."""
    import wearsim.case.translate  # noqa: F401
    import wearsim.study.runner  # noqa: F401


def test_at_least_sixty_cases():
    assert len(BAD) >= 60 and len({b[0] for b in BAD}) == len(BAD)


@pytest.mark.parametrize(("files", "args", "expected"), [b[1:] for b in BAD],
                         ids=[b[0] for b in BAD])
def test_bad_input(tmp_path, monkeypatch, capsys, files, args, expected):
    """Exit status 2, one line naming the place, no file written or changed, < 10 s."""
    _write(tmp_path, files)
    monkeypatch.chdir(tmp_path)
    before = _snapshot(tmp_path)
    start = time.perf_counter()
    with pytest.raises(SystemExit) as info:
        main(args)
    seconds = time.perf_counter() - start
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert info.value.code == 2, err
    assert len(lines) == 1 and lines[0].startswith("wearsim: error: "), err
    assert expected in lines[0], lines[0]
    assert "Traceback" not in err
    assert _snapshot(tmp_path) == before
    assert seconds < 10.0, seconds


# --------------------------------------------------------------------------------------
# No silent nonsense: what used to be accepted or misplaced
# --------------------------------------------------------------------------------------

def test_base_case_paths_are_relative_to_the_base(tmp_path):
    """A case in another folder extends a shipped case: the base's vehicle.file and the
    base's own profile file resolve from the base's folder, the case's from its own."""
    from wearsim.case.schema import load_case
    from wearsim.case.translate import check_inputs, input_files

    base_dir = tmp_path / "base"
    base_dir.mkdir()
    (base_dir / "w.csv").write_text((CASES.parent / "profiles" / "S1002.csv").read_text())
    rel = os.path.relpath(CASES / "r500.yaml", base_dir)
    (base_dir / "b.yaml").write_text(f"extends: {rel}\nprofiles: {{wheel: w.csv}}\n")
    leaf_dir = tmp_path / "x" / "y"
    leaf_dir.mkdir(parents=True)
    (leaf_dir / "c.yaml").write_text("extends: ../../base/b.yaml\nname: c\n")
    case = load_case(leaf_dir / "c.yaml")
    assert case.resolve_path(case.vehicle.file, "vehicle.file") == CASES / "coach.yaml"
    assert case.resolve_path(case.profiles.wheel, "profiles.wheel") == base_dir / "w.csv"
    check_inputs(case)  # the vehicle and the profiles are found and read
    assert set(input_files(case)) >= {leaf_dir / "c.yaml", base_dir / "b.yaml",
                                      CASES / "r500.yaml", CASES / "study.yaml"}


def test_resume_refusal_names_the_setting(tmp_path, capsys):
    from wearsim.results.runfile import describe_differences

    text = describe_differences({"wear": {"m": 8}, "track": {"radius": 500}},
                                {"wear": {"m": 16}, "track": {"radius": 500}})
    assert text == "wear.m: 8 in the file, 16 now"


def test_compare_says_what_differs_and_refuses_other_distances(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    _run_file(tmp_path / "a.h5", 1)
    _run_file(tmp_path / "b.h5", 2)
    with h5py.File(tmp_path / "b.h5", "a") as f:
        f["parameters"].attrs["track.radius"] = 1000.0
    with pytest.raises(SystemExit) as info:
        main(["compare", "a.h5", "b.h5", "-o", "out"])
    assert info.value.code == 2 and "different distances" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()
    with pytest.raises(SystemExit) as info:
        main(["compare", "a.h5", "b.h5", "-o", "out", "--allow-different", "--json"])
    assert info.value.code in (0, None)
    captured = capsys.readouterr()
    assert "track.radius: 500.0 / 1000.0" in captured.err
    import json

    summary = json.loads(captured.out)
    assert summary["steps_by_file"] == [1, 2] and summary["distance_m_by_file"] == [280, 560]
    assert len(summary["differences"]) == 2
    # a second call does not replace the report without --force
    before = (tmp_path / "out" / "compare.json").read_bytes()
    with pytest.raises(SystemExit) as info:
        main(["compare", "a.h5", "b.h5", "-o", "out", "--allow-different"])
    assert info.value.code == 2 and "exists" in capsys.readouterr().err
    assert (tmp_path / "out" / "compare.json").read_bytes() == before


def test_contact_warns_outside_kalkers_table(capsys):
    with pytest.raises(SystemExit) as info:
        main(["contact", "--N", "1e5", "--a", "6e-3", "--b", "3e-4"])
    assert info.value.code in (0, None)
    assert "outside Kalker's table" in capsys.readouterr().err
