"""A strip of robot snapshots rendered offscreen by MuJoCo on the CPU (optional report item).

The pose of each snapshot is the recorded ground truth (pelvis) plus the encoders; the scene is
the robot on a flat floor (terrain pieces are not redrawn). Rendering needs an OpenGL platform
(`MUJOCO_GL=egl` or `osmesa`); it runs in a child process, because MuJoCo picks its GL backend
at import time and a failing GL context must not take the caller down. Without GL the strip is
skipped and the reason returned.

    python -m walkman_locomotion.tools.report.snapshots RUN.mcap OUT.png [--count 6]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

GL_BACKENDS = ("egl", "osmesa")


def render_strip(
    mcap: str | Path,
    out_png: str | Path,
    variant: str | None = None,
    foot_size: tuple[float, float] | None = None,
    count: int = 6,
    timeout: float = 120.0,
) -> tuple[bool, str]:
    """Render `count` snapshots of a run into one PNG, trying the CPU GL backends in turn.

    Returns:
        (written, reason): reason says why nothing was written ('' on success).
    """
    args = [sys.executable, "-m", __name__, str(mcap), str(out_png), "--count", str(count)]
    if variant:
        args += ["--variant", variant]
    if foot_size:
        args += ["--foot-size", *(str(v) for v in foot_size)]
    backends = [os.environ["MUJOCO_GL"]] if os.environ.get("MUJOCO_GL") else list(GL_BACKENDS)
    reason = "no GL backend tried"
    for backend in backends:
        env = {**os.environ, "MUJOCO_GL": backend}
        if backend == "osmesa":
            env.setdefault("PYOPENGL_PLATFORM", "osmesa")
        try:
            result = subprocess.run(args, env=env, capture_output=True, text=True, timeout=timeout)
        except subprocess.TimeoutExpired:
            reason = f"MUJOCO_GL={backend}: timed out after {timeout:.0f} s"
            continue
        if result.returncode == 0 and Path(out_png).is_file():
            return True, ""
        tail = (result.stderr or result.stdout).strip().splitlines()
        reason = f"MUJOCO_GL={backend}: {tail[-1] if tail else f'exit {result.returncode}'}"
        if result.returncode == 3:  # no ground truth: no backend will help
            break
    return False, reason


def _render(
    mcap: Path,
    out_png: Path,
    variant: str | None,
    foot_size: tuple[float, float] | None,
    count: int,
    width: int = 320,
    height: int = 400,
) -> int:
    import matplotlib.image
    import mujoco

    import walkman_description as wd
    from walkman_locomotion.tools.report.context import infer_variant
    from walkman_locomotion.tools.report.kinematics import match_stamps
    from walkman_locomotion.tools.report.series import load_run
    from walkman_msgs_py import frames, topics

    run = load_run(
        mcap, max_rate=50.0, topic_names=(topics.GROUND_TRUTH.name, topics.JOINT_STATES.name)
    )
    if not run.has(topics.GROUND_TRUTH.name, topics.JOINT_STATES.name):
        print("no ground truth and joint states in the recording", file=sys.stderr)
        return 3
    gt, js = run.series[topics.GROUND_TRUTH.name], run.series[topics.JOINT_STATES.name]
    variant = variant or infer_variant(js.names) or "lower_body"
    model = (
        wd.load_mujoco(variant, foot_size, floor=True)
        if foot_size
        else wd.load_mujoco(variant, floor=True)
    )
    data = mujoco.MjData(model)
    i_gt, i_js = match_stamps(gt.t, js.t, 0.02)
    picks = np.unique(np.linspace(0, len(i_gt) - 1, count).round().astype(int))
    adr = {n: int(model.joint(n).qposadr[0]) for n in js.names}
    renderer = mujoco.Renderer(model, height, width)
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.distance, camera.azimuth, camera.elevation = 3.2, 135.0, -15.0
    tiles = []
    for k in picks:
        a, b = i_gt[k], i_js[k]
        data.qpos[:3] = gt["p_base"][a]
        data.qpos[3:7] = frames.quat_xyzw_to_wxyz(gt["q_base"][a])
        for j, name in enumerate(js.names):
            data.qpos[adr[name]] = js["q"][b][j]
        mujoco.mj_forward(model, data)
        camera.lookat[:] = [gt["p_base"][a][0], gt["p_base"][a][1], 0.7]
        renderer.update_scene(data, camera)
        tiles.append(renderer.render().copy())
    renderer.close()
    strip = np.concatenate(tiles, axis=1)
    out_png.parent.mkdir(parents=True, exist_ok=True)
    matplotlib.image.imsave(out_png, strip)
    return 0


def main(argv: list[str] | None = None) -> int:
    """CLI (the child process of `render_strip`); exit 3 = nothing to render."""
    parser = argparse.ArgumentParser(description="Render a strip of snapshots of a recorded run.")
    parser.add_argument("mcap", type=Path)
    parser.add_argument("out", type=Path)
    parser.add_argument("--count", type=int, default=6)
    parser.add_argument("--variant", default=None)
    parser.add_argument("--foot-size", type=float, nargs=2, default=None)
    args = parser.parse_args(argv)
    foot = tuple(args.foot_size) if args.foot_size else None
    return _render(args.mcap, args.out, args.variant, foot, args.count)


if __name__ == "__main__":
    sys.exit(main())
