"""CLI ``flexpkm modes`` and ``flexpkm frf`` (issue 3 item 5): JSON layout, errors, plots.

Each CLI number is checked against the library function that produces it.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from flexpkm.analysis.dynamic_stiffness import frf_direct, frf_modal, rayleigh_coefficients
from flexpkm.analysis.modal import modal_analysis
from flexpkm.fem import assemble
from flexpkm.fem.pkm import machine_frame
from flexpkm.models import load_model
from tests.cli_helpers import run_cli


def test_modes_json_matches_library() -> None:
    r = run_cli("modes", "--model", "prototype3", "--config", "AA", "--modes", "5", "--json")
    assert r.exit_code == 0, r.stderr
    data = json.loads(r.stdout)
    assert {"natural_freq_hz", "zeta", "rigid_modes", "configuration"} <= set(data)
    ref = modal_analysis(assemble(machine_frame(load_model("prototype3"), "AA").frame), 5)
    np.testing.assert_allclose(data["natural_freq_hz"], ref.freq_hz, rtol=1e-9)
    assert data["rigid_modes"] == 0
    assert data["configuration"]["name"] == "AA"


def test_modes_table_and_pose_and_joints() -> None:
    r = run_cli("modes", "--model", "mmt", "--pose", "0.002,0.001,0.13", "--modes", "3")
    assert r.exit_code == 0, r.stderr
    assert "dominant part" in r.stdout
    r2 = run_cli(
        "modes", "--model", "prototype3", "--joints", "0,0,0,0,0,0", "--modes", "3", "--json"
    )
    r3 = run_cli("modes", "--model", "prototype3", "--config", "Home", "--modes", "3", "--json")
    np.testing.assert_allclose(
        json.loads(r2.stdout)["natural_freq_hz"],
        json.loads(r3.stdout)["natural_freq_hz"],
        rtol=1e-9,
    )


def test_joints_and_pose_are_given_in_degrees() -> None:
    """The CLI's --joints and --pose angles are degrees; the library takes radians."""
    args = ("--model", "prototype3", "--modes", "4", "--json")
    by_joints = json.loads(run_cli("modes", "--joints", "15,0.02,-15,0,15,0", *args).stdout)
    model = load_model("prototype3")
    joints = [np.deg2rad(15.0), 0.02, np.deg2rad(-15.0), 0.0, np.deg2rad(15.0), 0.0]
    mf = machine_frame(model, joints=joints)
    np.testing.assert_allclose(by_joints["configuration"]["theta_deg"], [15.0, -15.0, 15.0])
    ref = modal_analysis(assemble(mf.frame), 4)
    np.testing.assert_allclose(by_joints["natural_freq_hz"], ref.freq_hz, rtol=1e-12)
    pose = mf.configuration.to_dict()["pose"]
    text = ",".join(repr(pose[k]) for k in ("x_m", "y_m", "z_m", "a_deg", "b_deg", "c_deg"))
    by_pose = json.loads(run_cli("modes", "--pose", text, *args).stdout)
    np.testing.assert_allclose(by_pose["natural_freq_hz"], ref.freq_hz, rtol=1e-9)


def test_modes_set_override_changes_result() -> None:
    a = json.loads(run_cli("modes", "--model", "mmt", "--modes", "2", "--json").stdout)
    b = json.loads(
        run_cli(
            "modes",
            "--model",
            "mmt",
            "--modes",
            "2",
            "--json",
            "--set",
            "materials.aluminium.youngs_modulus=280e9",
        ).stdout
    )
    assert b["natural_freq_hz"][0] > a["natural_freq_hz"][0]


def test_frf_json_layout_and_values(tmp_path: Path) -> None:
    png = tmp_path / "frf.png"
    r = run_cli(
        "frf",
        "--model",
        "prototype2",
        "--config",
        "BB",
        "--fmax-hz",
        "500",
        "--n-freq",
        "50",
        "--plot",
        str(png),
        "--json",
    )
    assert r.exit_code == 0, r.stderr
    data = json.loads(r.stdout)
    assert set(data["receptance_m_per_N"]) >= {"xx", "xy", "xz", "yy", "yz", "zz", "yx", "zx", "zy"}
    assert set(data["min_dynamic_stiffness_N_per_m"]) == {"x", "y", "z"}
    assert len(data["freq_hz"]) == 50 and abs(data["freq_hz"][-1] - 500) < 1e-9
    fe = assemble(machine_frame(load_model("prototype2"), "BB").frame)
    # the default is the exact modal FRF: the truncated modes' residual compliance included
    assert data["residual_compliance"] is True
    w = 2 * np.pi * np.asarray(data["freq_hz"])
    ref = frf_modal(modal_analysis(fe, 30), w, residual=True)
    got = data["receptance_m_per_N"]["xy"]["re"]
    np.testing.assert_allclose(got, ref.H[0, 1].real, rtol=1e-9, atol=1e-18)
    assert png.stat().st_size > 1000


def test_frf_direct_and_frame() -> None:
    r = run_cli("frf", "--model", "mmt", "--method", "direct", "--n-freq", "20")
    assert r.exit_code == 0, r.stderr
    assert "min dynamic stiffness" in r.stdout
    # --json: the direct solution with Rayleigh damping from the library's two-point fit
    r = run_cli("frf", "--model", "mmt", "--method", "direct", "--n-freq", "20", "--json")
    data = json.loads(r.stdout)
    fe = assemble(machine_frame(load_model("mmt"), "Home").frame)
    modes = modal_analysis(fe, 30)
    w = 2 * np.pi * np.asarray(data["freq_hz"])
    ab = rayleigh_coefficients(float(np.mean(modes.zeta)), float(modes.omega[0]), float(w[-1]))
    ref = frf_direct(fe, w, rayleigh=ab)
    np.testing.assert_allclose(
        data["receptance_m_per_N"]["zz"]["im"], ref.H[2, 2].imag, rtol=1e-9, atol=1e-18
    )
    assert data["method"] == "direct"
    r = run_cli("modes", "--frame", "portal_frame", "--modes", "3", "--json")
    assert r.exit_code == 0, r.stderr
    assert json.loads(r.stdout)["frame"] == "portal_frame"


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (
            ("modes", "--model", "prototype3", "--pose", "0,0,0.2"),
            "--pose: model 'prototype3' takes 6 values x,y,z [m],a,b,c [deg]",
        ),
        (("modes", "--model", "prototype3", "--pose", "0,0,0.9,0,0,0"), "unreachable"),
        (("modes", "--model", "prototype3", "--config", "ZZ"), "unknown configuration"),
        (("modes", "--model", "mmt", "--pose", "-0.0225,0,0.135"), "singular"),
        (
            ("modes", "--model", "prototype3", "--config", "AA", "--pose", "0,0,0.3,0,0,0"),
            "at most one",
        ),
        (("modes", "--frame", "portal_frame", "--config", "AA"), "--frame takes no --config"),
        (
            ("modes", "--model", "prototype3", "--joints", "1,2"),
            "--joints: model 'prototype3' takes 6 values",
        ),
        (("modes", "--model", "mmt", "--set", "link.colour=1"), "unknown --set key"),
        (("frf", "--model", "mmt", "--fmax-hz", "-3"), "--fmax-hz"),
        (("frf", "--model", "mmt", "--method", "fast"), "--method"),
        (("frf", "--model", "mmt", "--plot", "x.bmp"), "--plot"),
        (("modes", "--model", "smartlink"), "expected a 'pkm' model"),
        # fuzzing: a LinAlgError traceback, overflow warnings with exit 0, an FE message
        (("modes", "--set", "link.length=1e300"), "link.length must be within +-1000 m"),
        (("frf", "--set", "link.length=1e300"), "link.length must be within +-1000 m"),
        (("modes", "--set", "structure.rail_stiffness=inf"), "structure.rail_stiffness"),
        (("frf", "--n-freq", "2", "--fmax-hz", "1e300"), "--fmax-hz must be <= 1e+06 Hz"),
        (("frf", "--fmax-hz", "inf"), "--fmax-hz must be a finite number"),
        (("frf", "--fmax-hz", "nan"), "--fmax-hz must be a finite number"),
        (("frf", "--fmax-hz", "0"), "--fmax-hz must be > 0"),
        (("frf", "--n-freq", "1"), "--n-freq must be >= 2"),
        (("frf", "--n-freq", "20001"), "--n-freq must be <= 20000"),
        (("frf", "--plot", ""), "--plot must end in"),  # was silently ignored (exit 0)
        (("modes", "--set", "link.outer_diameter=1e300"), "link.outer_diameter must be <="),
        # the pose message was a multi-line numpy repr
        (("modes", "--pose", "0,0,0.3,1e300,0,0"), "--pose: a must lie within -360..360 deg"),
    ],
)
def test_bad_input_exits_2_with_one_line(args: tuple[str, ...], message: str) -> None:
    r = run_cli(*args)
    assert r.exit_code == 2
    assert message in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def test_frf_rotations_gives_6x6() -> None:
    r = run_cli("frf", "--model", "mmt", "--rotations", "--n-freq", "10", "--json")
    assert r.exit_code == 0, r.stderr
    data = json.loads(r.stdout)
    assert len(data["receptance_m_per_N"]) == 9  # translation x translation [m/N]
    rot = data["rotational"]
    assert len(rot["receptance_rad_per_N_m"]) == 9 and len(rot["receptance_m_per_N_m"]) == 9
    assert set(data["min_dynamic_stiffness_N_per_m"]) == {"x", "y", "z"}


def test_frf_unwritable_plot_exits_2_naming_it(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("x")
    r = run_cli("frf", "--model", "mmt", "--n-freq", "5", "--plot", str(blocker / "f.png"))
    assert r.exit_code == 2, (r.stdout, r.stderr)
    assert f"--plot: {str(blocker)!r} is not a directory" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
