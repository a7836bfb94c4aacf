"""`lynx-qp pose`'s report, whole: the text at the course's reference configuration (LYNX.md's
values), the JSON against the library, a prismatic arm's units; the interrupt test of main."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import lynx_qp as lq
from lynx_qp.cli import _interrupted, main

ARMS = Path(__file__).resolve().parents[1] / "examples" / "arms"

# LYNX.md at q = 0: end effector (0.255325, 0, 0.22225), rotation rows [0 0 1], [0 -1 0],
# [1 0 0]; singular values 1.766286, 1.032081, 1, 0.16734, 0.092563.
AT_ZERO = """\
arm: lynx (n = 5)
q [rad]: +0.000000 +0.000000 +0.000000 +0.000000 +0.000000

end-effector pose T0e (rotation | position [m]):
   +0.000000  +0.000000  +1.000000  +0.255325
   -0.000000  -1.000000  +0.000000  -0.000000
   +1.000000  -0.000000  -0.000000  +0.222250
   +0.000000  +0.000000  +0.000000  +1.000000

end effector position [m]: +0.255325 -0.000000 +0.222250
geometric Jacobian of the end effector (base frame; rows [m/s] then [rad/s] per unit joint speed [rad/s]):
 vx  +0.000000  +0.146050  -0.000000  -0.000000  +0.000000
 vy  +0.255325  +0.000000  +0.000000  +0.000000  -0.000000
 vz  -0.000000  -0.255325  -0.255325  -0.068000  -0.000000
 wx  +0.000000  +0.000000  +0.000000  +0.000000  +1.000000
 wy  +0.000000  +1.000000  +1.000000  +1.000000  +0.000000
 wz  +1.000000  +0.000000  +0.000000  +0.000000  -0.000000

singular values: 1.76629 1.03208 1 0.16734 0.0925626
manipulability: 0.0282365   condition number: 19.0821   rank: 5 (position rows: 3)
"""


def test_the_text_report_at_zero(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["pose"]) == 0
    assert capsys.readouterr().out == AT_ZERO


def test_a_joint_points_report(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["pose", "0", "0", "0", "0", "0", "--joint", "3"]) == 0
    out = capsys.readouterr().out
    assert "joint point 3 position [m]: +0.187325 -0.000000 +0.222250\n" in out
    assert "geometric Jacobian of the joint point 3 (base frame;" in out
    assert "singular values: 1.44253 1.01739 0.103007 0 0\n" in out
    assert "manipulability: 0   condition number: inf   rank: 3 (position rows: 3)\n" in out


def test_the_json_report_is_the_librarys(capsys: pytest.CaptureFixture[str]) -> None:
    q = np.array([0.3, -0.4, 0.5, -0.6, 0.7])
    assert main(["pose", *map(str, q), "--json"]) == 0
    text = capsys.readouterr().out
    report = json.loads(text)
    assert text.startswith('{\n  "arm": "lynx",\n')  # indented by 2 for a person to read
    robot = lq.lynx()
    J = robot.jacobian(q)
    assert (report["arm"], report["q_rad"], report["joint"]) == ("lynx", q.tolist(), None)
    np.testing.assert_allclose(report["end_effector_pose"], robot.fk(q), atol=1e-15)
    np.testing.assert_allclose(report["point_position_m"], robot.fk(q)[:3, 3], atol=1e-15)
    np.testing.assert_allclose(report["jacobian"], J, atol=1e-15)
    np.testing.assert_allclose(report["singular_values"], lq.singular_values(J), atol=1e-15)
    assert report["manipulability"] == pytest.approx(lq.manipulability(J))
    assert report["condition_number"] == pytest.approx(lq.condition_number(J))
    assert (report["rank"], report["position_rank"]) == (5, 3)


def test_a_singular_jsons_condition_number_is_null(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["pose", "0", "0", "0", "0", "0", "--joint", "3", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["condition_number"] is None and report["manipulability"] == 0.0


def test_a_prismatic_arm_gives_units_per_joint(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["pose", "--arm", str(ARMS / "gantry.urdf"), "--end-effector", "tool"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("arm: gantry (n = 4)\nq [m, rad, rad, rad]: +0.000000 +0.000000 +0.000000 +0.000000\n")
    assert "per unit joint speed, rad/s or m/s):\n" in out


def test_an_interrupt_is_found_through_causes_and_contexts() -> None:
    def raised(make: object) -> BaseException:
        try:
            make()  # type: ignore[operator]
        except BaseException as error:
            return error
        raise AssertionError

    def caused() -> None:
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as interrupt:
            raise SystemError("returned a result with an exception set") from interrupt

    def during() -> None:
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt:
            raise ValueError("while handling") from None

    def deep() -> None:
        try:
            caused()
        except SystemError:
            raise RuntimeError("wrapped") from None

    assert _interrupted(raised(caused))
    assert not _interrupted(raised(during))  # `from None`: the interrupt was handled, not the cause
    assert _interrupted(KeyboardInterrupt())
    assert not _interrupted(ValueError("plain"))
    loop = ValueError("a")
    loop.__context__ = ValueError("b")
    loop.__context__.__context__ = loop
    assert not _interrupted(loop)  # a cycle ends
    chained = SystemError("x")
    chained.__context__ = KeyboardInterrupt()
    assert _interrupted(chained)
    assert _interrupted(raised(deep)) is False  # from None hides the chain below


def test_command_line_angles_and_their_edges() -> None:
    from lynx_qp.cli import _angle, _negative_angle

    assert _negative_angle("-pi/2") == repr(-np.pi / 2)
    assert _negative_angle("-0.5*pi") == repr(-np.pi / 2)
    assert _negative_angle("--json") == "--json"  # an option stays an option
    assert _negative_angle("-pie") == "-pie"  # not an angle: argparse reports it
    assert _negative_angle("-0.5") == "-0.5" and _negative_angle("pi") == "pi"
    assert _angle("0.25") == 0.25 and _angle("2pi") == pytest.approx(2 * np.pi)
    import argparse

    with pytest.raises(argparse.ArgumentTypeError, match=r"invalid joint position: 'x' \(a number, or like"):
        _angle("x")


def test_show_cuts_long_values() -> None:
    from lynx_qp._fields import show

    assert show([1, 2]) == "[1, 2]"
    long = list(range(100))
    assert len(repr(long)) > 80 and show(long) == repr(long)[:77] + "..." and len(show(long)) == 80
    exact = "x" * 78  # repr adds the quotes: 80 characters, kept whole
    assert show(exact) == repr(exact)


def test_a_never_recovering_runs_reason() -> None:
    from lynx_qp.bench.random_sweep import _reason

    assert _reason({"final_limit_gap_rad": 0.5e-3, "final_sigma_min": 0.001}) == "ends pressed against a joint limit"
    assert _reason({"final_limit_gap_rad": 1e-3, "final_sigma_min": 0.0123}) == (
        "still converging at a near-singular pose (sigma_min 0.0123 m/rad)"
    )
    assert _reason({"final_limit_gap_rad": 0.1, "final_sigma_min": 0.02}) == "other"
    assert _reason({}) == "other"  # rows of an older results.json


@pytest.mark.parametrize(
    ("argv", "orig_argv", "expected"),
    [
        (["/usr/bin/lynx-qp", "run"], ["python", "/usr/bin/lynx-qp", "run"], True),
        (["lynx-qp"], ["python", "lynx-qp"], True),
        (["/src/lynx_qp/cli.py", "pose"], ["python", "/src/lynx_qp/cli.py", "pose"], True),
        (["C:\\src\\lynx_qp\\cli.py"], ["python", "C:\\src\\lynx_qp\\cli.py"], True),
        (["-m", "run"], ["python", "-m", "lynx_qp.cli", "run"], True),  # while -m imports the package
        (["-m"], ["python", "-m", "lynx_qp"], False),
        (["-m"], ["python", "-m", "other.cli", "lynx_qp.cli"], False),
        (["my_script.py"], ["python", "my_script.py", "-m", "x"], False),
        (["lynx-qp-extra"], ["python", "lynx-qp-extra"], False),
        ([""], ["python"], False),
        ([], [], False),
    ],
)
def test_the_command_is_told_from_a_library_import(
    monkeypatch: pytest.MonkeyPatch, argv: list[str], orig_argv: list[str], expected: bool
) -> None:
    import sys

    from lynx_qp._interrupt import from_cli

    monkeypatch.setattr(sys, "argv", argv)
    monkeypatch.setattr(sys, "orig_argv", orig_argv)
    assert from_cli() is expected


def test_a_ctrl_c_while_starting_writes_one_line_and_exits_130(monkeypatch: pytest.MonkeyPatch) -> None:
    """The handler itself (the real Ctrl-C while importing is tests/test_interrupt.py's)."""
    import signal

    from lynx_qp import _interrupt

    calls: list[tuple[str, object]] = []
    from types import SimpleNamespace

    fake_os = SimpleNamespace(
        write=lambda fd, data: calls.append(("write", (fd, data))), _exit=lambda code: calls.append(("exit", code))
    )
    monkeypatch.setattr(_interrupt, "os", fake_os)  # this module's os only: other threads keep the real one
    _interrupt.while_starting(signal.SIGINT, None)
    assert calls == [("write", (2, b"error: interrupted; nothing was written\n")), ("exit", 130)]
