"""The ``wbc`` command line."""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import tempfile

from wbc.errors import ParameterError, WbcError

import robots

from .scenario import CONTROLLERS

ROBOTS = robots.available()


def _bench(args) -> int:
    from .bench import format_report, run_benchmark

    if args.export_problem:
        import robots

        from .peers import export_problem
        from .stacks import double_support

        path = export_problem(double_support(robots.load("huron", bent_knees=True)), args.export_problem)
        print(f"problem written to {path} (for ../shared/peers/tsid_bench.py and placo_bench.py: PEER_CFG={path})")
        return 0
    if args.replay:
        from .replay_bench import format_replay, replay_benchmark
        from .thesis import get

        report = replay_benchmark(get(args.replay), args.rounds)
        print(json.dumps(report, indent=2) if args.json else format_replay(report))
        return 0
    if args.steps < args.rounds:
        raise ParameterError(f"--steps {args.steps} must be at least --rounds {args.rounds}")
    report = run_benchmark(args.steps, args.backend, args.peer, args.rounds)
    print(json.dumps(report, indent=2) if args.json else format_report(report))
    return 0


def _demo(args) -> int:
    from .demo import run_standing_demo

    result = run_standing_demo(args.robot, args.duration, args.solver)
    print(json.dumps(result, indent=2))
    return 0


def _soak(args) -> int:
    from .outputs import run_folder
    from .soak import RECOVERED_M, STANDING_MAX_N, run_soak, soak_report, soak_scenario

    # the pushes scale with the soaked controller's own maxima where they are measured, else with the thesis's
    gains = _with_presets(soak_scenario(args.duration, args.seed, args.fraction, args.robot), args).standing_gains
    measured = STANDING_MAX_N.get(args.robot, {})
    maxima = next((name for _, name, preset in _presets() if preset == gains and name in measured), "approach2")
    scenario = _with_presets(soak_scenario(args.duration, args.seed, args.fraction, args.robot, maxima=maxima), args)
    folder = run_folder(args.out, scenario.name, scenario.robot)
    print(f"soak on {scenario.robot}, {scenario.label()}: {scenario.description}, {args.duration:.0f} s; log streamed to "
          f"{folder}/log/", flush=True)
    result, memory = run_soak(scenario, os.path.join(folder, "log"))
    report = soak_report(result, memory)
    with open(os.path.join(folder, "soak.json"), "w") as f:
        json.dump(report, f, indent=2)
    status = f"FELL ({report['fall_reason']})" if report["fell"] else "stood"
    print(f"  {status}; {report['recovered']} of {report['pushes']} pushes recovered ({report['pushes_scheduled']} "
          f"scheduled; CoM within "
          f"{RECOVERED_M * 1e3:.0f} mm of its reference before the next), slowest {_number(report['recovery_s_max'], '.2f')} s, "
          f"largest CoM error just before a push {_number(report['com_error_before_next_mm_max'], '.2f')} mm")
    creep = ", ".join(f"{c:.2f}" for c in report["sole_creep_mm"])
    yaw = ", ".join(f"{y:+.2f}" for y in report["sole_yaw_deg"])
    print(f"  soles crept {creep} mm and turned {yaw} deg over the run")
    growth = report["own_memory_growth_mb"]
    print(f"  memory: log {report['log_mb']:.1f} MB on disk, the process's own "
          f"{report['own_memory_mb'][-1][1]:.1f} MB at the end, growth {_number(growth, '.2f')} MB along the run; "
          f"wall {report['wall_seconds']:.0f} s")
    print(f"  {folder}/soak.json")
    return 1 if report["fell"] else 0


def _sweep(args) -> int:
    from .sweep import QUALITY_SHARE, grid, maxima, sweep
    from .sweep_plots import fig41, polar_plot, survival_maps, with_bounds

    def floats(text: str, option: str) -> list[float]:
        try:
            if ":" in text:
                start, stop, step = (float(x) for x in text.split(":"))
                if not step > 0:
                    raise ValueError
                count = int(math.floor((stop - start) / step + 1e-9)) + 1
                return [round(start + k * step, 9) for k in range(count)]  # keys that a rerun meets again
            return [float(x) for x in text.split(",")]
        except ValueError:
            raise ParameterError(f"{option} takes START:STOP:STEP or a comma-separated list, got {text!r}") from None

    directions = int(args.directions) if args.directions.isdigit() else floats(args.directions, "--directions")
    if directions == 0:
        raise ParameterError("--directions takes a count >= 1 of evenly spaced directions, or angles such as 0.0,90.0")
    trials = grid(args.controllers.split(","), args.robots.split(","), directions, floats(args.forces, "--forces"),
                  floats(args.heights, "--heights"), floats(args.durations, "--durations"), args.faults.split(","))
    for trial in {(t.controller, t.robot, t.fault, t.height_m, t.duration_s): t for t in trials}.values():
        trial.scenario()  # an unknown controller, robot or fault, a bad height or duration: named before any runs
    _writable_folder(os.path.join(args.out, "sweep"), "--out")
    table = os.path.join(args.out, "sweep", "table.parquet")
    where = args.scheduler or ("this process" if args.workers == 0 else f"a local cluster of {args.workers or os.cpu_count()} workers")
    print(f"{len(trials)} trials on {where}; the table: {table} (a rerun skips the trials already in it)", flush=True)
    out = sweep(trials, table, workers=args.workers, scheduler=args.scheduler, timeout_s=args.timeout)
    failed = out[out["status"] != "ok"]
    print(f"  {len(out)} trials in the table, {len(failed)} failed" + (f": {failed['error'].iloc[0]}" if len(failed) else ""))
    folder = os.path.join(args.out, "sweep")
    summary = with_bounds(maxima(out))
    summary.to_csv(os.path.join(folder, "maxima.csv"), index=False)
    for row in summary.itertuples(index=False):
        print(f"  {row.controller:20s} {row.robot:10s} {row.fault:10s} {row.direction_deg:6.1f} deg: robust maximum "
              f"{_number(row.robust_maximum_n, 'g')} N (first fall {_number(row.first_fall_n, 'g')} N), "
              f"{_number(row.of_bound, '.2f')} of the LIPM ankle bound {row.ankle_bound_ns:.1f} N s, "
              f"{_number(row.of_push_bound, '.2f')} of the bound for the push as applied {row.push_bound_ns:.1f} N s"
              + (f", {_number(row.of_step_bound, '.2f')} of the one-step bound {row.step_bound_ns:.1f} N s"
                 if _number(row.step_bound_ns, 'g') != "n/a" else "")
              + f"; chattering up to {QUALITY_SHARE:.0%} of it {_number(row.chattering_max, '.3f')}")
    pictures = [polar_plot(summary, os.path.join(folder, "polar.png"))] + survival_maps(out, folder)
    pictures += [p for p in [fig41(summary, os.path.join(folder, "fig41.png"))] if p]
    print(f"  {os.path.join(folder, 'maxima.csv')}; pictures: {', '.join(os.path.basename(p) for p in pictures)}")
    return 0


def _list(args) -> int:
    from .thesis import SCENARIOS

    for name, scenario in SCENARIOS.items():
        print(f"{name:24s} {scenario.description}")
    return 0


def _maxpush(args) -> int:
    from .bounds import BOUND_NAMES, scenario_bounds
    from .maxpush import push_outcome, robust_maximum
    from .outputs import run_folder
    from .thesis import get

    scenario = _with_presets(get(args.scenario).with_options(robot=args.robot, approach=args.approach,
                                                             solver=args.solver, controller=args.controller), args)
    print(f"{scenario.name} on {scenario.robot}, {scenario.label()}: the push on a {args.coarse:g} N grid from "
          f"{args.low:g} to {args.high:g} N, the first fall's edge on a {args.fine:g} N grid", flush=True)
    result = robust_maximum(push_outcome(scenario, args.settle), args.low, args.high, args.coarse, args.fine,
                            log=lambda line: print(line, flush=True))
    if result.maximum is None:
        print(f"  falls already at {args.low:g} N")
    elif result.first_fall is None:
        print(f"  survives every push up to {args.high:g} N")
    else:
        print(f"  robust maximum {result.maximum:g} N: every push up to it survived; the first fall at "
              f"{result.first_fall:g} N; with the feet flat up to {_number(result.flat_maximum, 'g')} N")
    if result.islands:
        print(f"  survival is not monotonic: above the first fall, {', '.join(f'{f:g}' for f in result.islands)} N "
              "survived too")
    bounds, missing = scenario_bounds(scenario)
    if bounds and result.maximum is not None:
        impulse = result.maximum * scenario.pushes[0].duration
        for key, name in BOUND_NAMES.items():
            if key in bounds:
                print(f"  {impulse:.1f} N s: {impulse / bounds[key]:.2f} of {name} {bounds[key]:.1f} N s "
                      f"({bounds[key] / scenario.pushes[0].duration:.0f} N)")
    if missing:
        print(f"  {missing}")
    path = os.path.join(run_folder(args.out, scenario.name, scenario.robot), "maxpush.json")
    with open(path, "w") as f:
        json.dump({"scenario": scenario.name, "robot": scenario.robot, "controller": scenario.controller,
                   "approach": scenario.approach, "solver": scenario.solver,
                   "robust_maximum_n": result.maximum, "first_fall_n": result.first_fall,
                   "flat_maximum_n": result.flat_maximum,
                   "islands_n": result.islands, **bounds,
                   "trials": [{"force_n": t.force_n, "outcome": t.outcome} for t in result.trials]}, f, indent=2)
    print(f"  {path}")
    return 0


def _run(args) -> int:
    from .outputs import save_run
    from .scenario import run
    from .thesis import get

    noise = None
    if args.ft_noise is not None:
        try:
            noise = tuple(float(x) for x in args.ft_noise.split(","))
        except ValueError:
            noise = ()
        if len(noise) != 2 or not all(math.isfinite(x) and x >= 0 for x in noise):
            raise ParameterError(f"--ft-noise takes FORCE,TORQUE standard deviations (finite, >= 0), "
                                 f"got {args.ft_noise!r}")
    scenario = get(args.scenario).with_options(robot=args.robot, approach=args.approach, solver=args.solver,
                                               controller=args.controller, ft_noise=noise,
                                               control_period=args.control_period, faults=_faults(args))
    scenario = _with_presets(scenario, args)
    if args.weight_estimate is not None:
        scenario = _with_standing(scenario, weight_estimate_hz=args.weight_estimate)
    _writable_folder(args.out, "--out")  # the outputs' places, checked before the run
    if args.record:
        _writable_folder(os.path.dirname(os.path.abspath(args.record)), "--record")
    viewer = None
    if args.viewer or args.record or args.viewer_url:
        import robots
        from wbc.viewer import MeshcatViewer

        viewer = MeshcatViewer(robots.load(scenario.robot), fps=args.fps, record=bool(args.record),
                               zmq_url=args.viewer_url, address=args.viewer_address)
        print(f"meshcat viewer: {viewer.url}" + (f" ({viewer.note})" if viewer.note else ""), flush=True)
    failed = []  # outputs that could not be written: each is tried, and said
    try:
        result = run(scenario, viewer=viewer)
        if viewer is not None:
            fps = viewer.displayed_fps()
            result.metrics["viewer_fps"] = fps
            print(f"  viewer: {viewer.frames} frames, {fps:.1f} frames per wall second" if fps else "  viewer: no frame")
        try:
            out_dir = save_run(result, args.out)
        except OSError as exc:
            out_dir = None
            failed.append(f"metrics, log and plots in {args.out}: {exc}")
        if args.record:
            try:
                print(f"  recording: {viewer.save_html(args.record)}")
            except OSError as exc:
                failed.append(f"recording {args.record}: {exc}")
    finally:
        if viewer is not None:
            viewer.close()
    m = result.metrics
    status = f"FELL ({m['fall_reason']})" if m["fell"] else "recovered"
    print(f"{scenario.name} on {m['robot']}, {scenario.label()}: {status}")
    if m["fell"]:
        print(f"  fell at {m['fell_at_s']:.2f} s (no peaks or recovery: a fallen robot's readings are no result), "
              f"real-time factor {_number(m['real_time_factor'], '.2f')}")
    elif not m.get("steps_taken"):  # the feet stayed where they were: peaks from the ankle mean something
        print(f"  x: CoP peak {m['cop_peak_m']:.3f} m and CoM peak {m['com_peak_m']:.3f} m from the ankle, recovery "
              f"{_number(m['recovery_time_s'], '.2f')} s, steady-state CoM error {m['steady_state_com_error_m'] * 1e3:.2f} mm")
        print(f"  y: CoP peak {m['cop_peak_y_m']:.3f} m and CoM peak {m['com_peak_y_m']:.3f} m from the start, recovery "
              f"{_number(m['recovery_time_y_s'], '.2f')} s, steady-state CoM error {m['steady_state_com_error_y_m'] * 1e3:.2f} mm;"
              f" real-time factor {_number(m['real_time_factor'], '.2f')}")
    if m.get("steps_taken"):
        rx, ry = (_number(m[k], ".2f") for k in ("settled_x_s", "settled_y_s"))
        steps = "; ".join(f"{s['swing']} {s['length_x_m']:+.2f}, {s['length_y_m']:+.2f} m in {s['duration_s']:.2f} s, "
                          f"landed {s['touchdown_error_x_m']:+.2f}, {s['touchdown_error_y_m']:+.2f} m off the plan"
                          for s in m["steps"])
        print(f"  {m['steps_taken']} step(s): {steps}")
        print(f"  settled over the new support after x {rx} s, y {ry} s; largest foot slip {m['foot_slip_m'] * 1e3:.0f} mm")
        margin = m["support_margin_min_m"]
        print(f"  the CoM travelled {m['com_travel_x_m']:+.2f}, {m['com_travel_y_m']:+.2f} m; smallest CoP margin to the "
              f"support of the moment {_number(None if margin is None else margin * 1e3, '+.0f')} mm (negative: "
              f"outside it); real-time factor {_number(m['real_time_factor'], '.2f')}")
    unsolved, relaxed = m.get("qp_fallbacks", 0), m.get("qp_relaxed_steps", 0)
    trouble = [f"{unsolved} control steps failed their QP ({relaxed} solved again with rows given up, "
               f"{unsolved - relaxed} held the last torques)"] if unsolved else []
    trouble += [f"{m[key]} {what}" for key, what in (
        ("qp_partial_steps", "kept only the levels above a failed one"),
        ("sensor_substituted_steps", "gave a failed F/T sensor's foot its last good reading")) if m.get(key)]
    if trouble:
        print(f"  warning: {'; '.join(trouble)}")
    times = ", ".join(f"{k.replace('_', ' ')} {v:.0f}" for k, v in m["step_time_us"].items())
    print(f"  per control step (median, us): {times}")
    if m.get("controller_time_by_phase_us"):
        phases = ", ".join(f"{k.replace('_', ' ')} {v['median']:.0f} (p99 {v['p99']:.0f})"
                           for k, v in m["controller_time_by_phase_us"].items())
        print(f"  controller by phase (median, us): {phases}")
    if out_dir is not None:
        print(f"  metrics, log and plots in {out_dir}/")
    for failure in failed:
        print(f"wbc: error: could not write the {failure}", file=sys.stderr)
    if failed:
        return 2
    return 1 if m["fell"] else 0


def _faults(args):
    """The simulator-only faults of the ``--mass-scale`` ... ``--dropout`` flags (None: none given)."""
    from wbc.sim import Dropout, Faults

    dropouts = []
    for text in args.dropout or ():
        parts = text.split(",")
        try:
            foot, start, duration = parts[0], float(parts[1]), float(parts[2])
        except (IndexError, ValueError):
            raise ParameterError(f"--dropout takes FOOT,START,DURATION[,freeze|zero], got {text!r}") from None
        dropouts.append(Dropout(foot, start, duration, *parts[3:4]))
    fields = {"mass_scale": args.mass_scale, "ground_mu": args.ground_mu, "joint_damping": args.joint_damping,
              "joint_friction": args.joint_friction, "saturate": args.saturate or None,
              "sensor_delay": args.sensor_delay, "control_delay": args.control_delay, "seed": args.seed,
              "dropout": tuple(dropouts) or None}
    given = {k: v for k, v in fields.items() if v is not None}
    return Faults(**given) if given else None


def _presets():
    """The standing presets: (the flag's attribute, the sweep's controller name, the gains)."""
    from .controllers import StandingGains

    return (("thesis_gains", "approach2", StandingGains()), ("capture_law", "capture", StandingGains.capture()),
            ("momentum_capture", "momentum-capture", StandingGains.momentum_capture()),
            ("quiet_feet", "quiet", StandingGains.quiet()))


def _presets_asked(args):
    """The standing presets the flags of :func:`_standing_flags` ask for, as (the sweep's controller
    name, the preset's gains); ``--thesis-gains`` is Table 3 alone and combines with none."""
    asked = [(name, gains) for flag, name, gains in _presets() if getattr(args, flag)]
    if args.thesis_gains and len(asked) > 1:
        others = ", ".join("--" + flag.replace("_", "-") for flag, _, _ in _presets()[1:] if getattr(args, flag))
        raise ParameterError(f"--thesis-gains is the thesis's Table 3 alone; it does not combine with {others}")
    return asked


def _with_presets(scenario, args):
    """The scenario with the standing presets its flags ask for (:func:`_standing_flags`).
    ``--thesis-gains`` sets Table 3 (the stepping controller's standing phases too). Each other preset is
    the fields it sets apart from Table 3, so that they combine; they apply to the scenario's own gains,
    or to Table 3 where the scenario has the defaults (``gains`` or ``stepping`` None). An ``--approach`` that the
    momentum controller's gains do not use is refused."""
    from dataclasses import fields, replace

    from .controllers import StandingGains, SteppingGains

    presets = _presets_asked(args)
    thesis = StandingGains()
    if args.thesis_gains:
        stepping = scenario.stepping or SteppingGains()
        scenario = scenario.with_options(gains=thesis, stepping=replace(stepping, standing=thesis))
    elif presets:  # each preset applies to Table 3 where the scenario has the defaults
        if scenario.gains is None:
            scenario = scenario.with_options(gains=thesis)
        if scenario.stepping is None:
            scenario = scenario.with_options(stepping=SteppingGains(standing=thesis))
    for _, preset in presets:
        changes = {f.name: getattr(preset, f.name) for f in fields(preset)
                   if getattr(preset, f.name) != getattr(thesis, f.name)}
        if changes:
            scenario = _with_standing(scenario, **changes)
    if getattr(args, "approach", None) is not None and scenario.controller == "momentum" \
            and not scenario.standing_gains.uses_approach:
        raise ParameterError(f"--approach {args.approach}: {scenario.name}'s standing controller ({scenario.label()}) "
                             "takes its Ḣ_y from the capture law, not Eq. 41/42; add --thesis-gains")
    return scenario


def _standing_flags(parser) -> None:
    """The standing controller's presets, for ``run``, ``maxpush`` and ``soak`` (:func:`_with_presets`): the
    last three are changes from Table 3 that combine (on a scenario with the default's gains, Table 3 plus
    them)."""
    parser.add_argument("--thesis-gains", action="store_true",
                     help="the thesis's Table 3 standing controller (StandingGains(): the sliding mode on L_x, Eq. 21-22, "
                          "Eq. 41/42 on H_y), in place of the scenario's gains (the default's, "
                          "StandingGains.momentum_capture(), but in thesis-* and quiet-standing, which have Table 3 "
                          "already, and the stepping controller's standing phases, stepping_standing_gains()); "
                          "combines with no other preset")
    parser.add_argument("--capture-law", action="store_true",
                     help="the standing controller's L_x from the capture point instead of the thesis's sliding "
                          "mode (StandingGains.capture(): feet flat to 140 N forward where the sliding mode rocks "
                          "from 100 N)")
    parser.add_argument("--momentum-capture", action="store_true",
                     help="the capture-point law with the angular momentum counted and the CoP kept for the "
                          "pendulum, on x and y, every sole corner loaded to 0.75 %% of the weight "
                          "(StandingGains.momentum_capture(): feet flat to 180 N forward on HURON, "
                          "where --capture-law rocks from 150 N; chattering under 0.01 in every direction up to 60 %% of "
                          "its robust maximum there; the default of the scenarios but thesis-*, quiet-standing and "
                          "step-*)")
    parser.add_argument("--quiet-feet", action="store_true",
                     help="the standing controller's soles kept loaded at every corner, 4 %% of the weight each, "
                          "and their forces kept from switching (StandingGains.quiet(): chattering 0.02 instead of "
                          "0.25-0.32 sideways on HURON; topples from 25 N backward)")


def _with_standing(scenario, **changes):
    """The scenario with ``changes`` to the standing controller's gains (the stepping controller's
    standing phases too)."""
    from dataclasses import replace

    from .controllers import SteppingGains

    stepping = scenario.stepping or SteppingGains()
    return scenario.with_options(gains=replace(scenario.standing_gains, **changes),
                                 stepping=replace(stepping, standing=replace(stepping.standing, **changes)))


def _number(value, spec: str) -> str:
    """A figure, or "n/a" for a missing one (None, or NaN where pandas holds a column of floats)."""
    return "n/a" if value is None or value != value else format(value, spec)


def _writable_folder(path: str, option: str) -> None:
    """Create ``path`` if missing; a :class:`ParameterError` naming ``option`` if it cannot hold files."""
    try:
        os.makedirs(path, exist_ok=True)
        with tempfile.TemporaryFile(dir=path):
            pass
    except OSError as exc:
        raise ParameterError(f"{option}: cannot write into {path!r} ({exc.strerror or exc})") from None


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="wbc", description="Whole-body QP control: scenarios, demo, benchmark")
    sub = parser.add_subparsers(dest="command", required=True)
    bench = sub.add_parser("bench", help="time one control step (state update + build + solve) of the weighted "
                                          "QP and of 2- and 3-level cascades, interleaved")
    bench.add_argument("--steps", type=int, default=3000, help="timed steps per configuration")
    bench.add_argument("--rounds", type=int, default=6, help="interleaved slices per configuration")
    bench.add_argument("--backend", default=None, help="daqp (default), proxqp, quadprog or a qpsolvers solver")
    bench.add_argument("--peer", choices=["placo"], default=None,
                       help="also run PlaCo's DynamicsSolver on the same problem, interleaved in the same process")
    bench.add_argument("--export-problem", metavar="FILE", default=None,
                       help="write the problem as JSON for the peers in ../shared/peers (TSID, PlaCo) and exit")
    bench.add_argument("--replay", metavar="SCENARIO", default=None,
                       help="instead: run SCENARIO once, then time its controller on the recorded inputs, --rounds "
                            "times, per phase of the stepping controller (standing, single, double support)")
    bench.add_argument("--json", action="store_true", help="print the figures as JSON")
    bench.set_defaults(func=_bench)
    sub.add_parser("list", help="the known scenarios").set_defaults(func=_list)
    run = sub.add_parser("run", help="simulate a scenario in pybullet; write metrics.json, log.npz and plots")
    run.add_argument("scenario")
    run.add_argument("--robot", choices=ROBOTS, default=None)
    run.add_argument("--approach", type=int, choices=[1, 2], default=None)
    run.add_argument("--solver", choices=["nullspace", "hqp"], default=None)
    run.add_argument("--controller", choices=list(CONTROLLERS), default=None,
                     help="momentum (the default's gains, or the thesis's with --thesis-gains), a Sec. 5.3 comparison "
                          "(lqr, stephens), or stepping (Ch. 7)")
    run.add_argument("--control-period", type=float, default=None, metavar="SECONDS",
                     help="run the controller every SECONDS (a multiple of the 1 ms simulation step; default 0.001)")
    run.add_argument("--out", default="out", help="output directory (a sub-directory per scenario)")
    run.add_argument("--viewer", action="store_true", help="show the run live in Meshcat (prints the URL)")
    faults = run.add_argument_group("faults", "the simulated robot differs from the controller's model "
                                               "(simulator only; see wbc.sim.Faults)")
    faults.add_argument("--mass-scale", type=float, default=None, help="every link's mass and inertia times this")
    faults.add_argument("--ground-mu", type=float, default=None, help="the ground's friction (the controller keeps its μ)")
    faults.add_argument("--joint-damping", type=float, default=None, help="unmodelled joint damping [N m s/rad]")
    faults.add_argument("--joint-friction", type=float, default=None, help="unmodelled joint friction [N m]")
    faults.add_argument("--saturate", action="store_true", help="the simulator clips torques at the effort limits")
    faults.add_argument("--sensor-delay", type=int, default=None, help="the controller reads N control steps late")
    faults.add_argument("--control-delay", type=int, default=None, help="the torques act N control steps late")
    faults.add_argument("--dropout", action="append", metavar="FOOT,START,DURATION[,MODE]",
                        help="a foot's F/T sensor frozen (MODE freeze, the default) or zero for a window [s]")
    faults.add_argument("--seed", type=int, default=None, help="the F/T noise's seed")
    run.add_argument("--weight-estimate", type=float, default=None, metavar="HZ",
                     help="model-error compensation: the weight the feet measure, low-passed at HZ (0.5 is "
                          "tested), against the model's (StandingGains.weight_estimate_hz: 0.5 in the default "
                          "controller, off in the thesis's; 0 turns it off)")
    _standing_flags(run)
    run.add_argument("--viewer-address", default="127.0.0.1", metavar="ADDRESS",
                     help="the interface the viewer's web page is served on (default: this machine only; "
                          "0.0.0.0 shares it with the network)")
    run.add_argument("--viewer-url", metavar="tcp://HOST:PORT", default=None,
                     help="show the run on a running meshcat-server (its zmq_url) and leave it running")
    run.add_argument("--record", metavar="FILE.html", help="write a self-contained HTML animation of the run")
    run.add_argument("--fps", type=float, default=30.0,
                     help="viewer display rate [frames per second: wall clock live, simulated clock when recording]")
    run.add_argument("--ft-noise", metavar="FORCE,TORQUE", default=None,
                     help="Gaussian noise std on the ankle F/T sensors [N, N m], e.g. 2,0.1")
    run.set_defaults(func=_run)
    maxpush = sub.add_parser("maxpush", help="the robust maximum push of a one-push scenario: every push up to "
                                              "it survives (scenarios/maxpush.py)")
    maxpush.add_argument("scenario", nargs="?", default="thesis-80N-approach2",
                         help="a one-push scenario (default thesis-80N-approach2, Table 3; standing-forward-170N has "
                              "the default controller)")
    maxpush.add_argument("--robot", choices=ROBOTS, default=None)
    maxpush.add_argument("--approach", type=int, choices=[1, 2], default=None)
    maxpush.add_argument("--solver", choices=["nullspace", "hqp"], default=None)
    maxpush.add_argument("--controller", choices=list(CONTROLLERS), default=None,
                     help="momentum (the default's gains, or the thesis's with --thesis-gains), a Sec. 5.3 comparison "
                          "(lqr, stephens), or stepping (Ch. 7)")
    _standing_flags(maxpush)
    maxpush.add_argument("--low", type=float, default=40.0, help="the grid's first force [N]")
    maxpush.add_argument("--high", type=float, default=200.0, help="the grid's last force [N]")
    maxpush.add_argument("--coarse", type=float, default=10.0, help="the survival map's step [N]")
    maxpush.add_argument("--fine", type=float, default=2.0, help="the step at the first fall's edge (<= 2) [N]")
    maxpush.add_argument("--settle", type=float, default=2.0, help="simulated seconds after the push [s]")
    maxpush.add_argument("--out", default="out")
    maxpush.set_defaults(func=_maxpush)
    sweep = sub.add_parser("sweep", help="push-survival sweep: controllers x robots x directions x forces x faults, "
                                          "on dask (scenarios/sweep.py)")
    sweep.add_argument("--controllers", default="momentum-capture",
                       help="comma-separated, of scenarios.sweep.CONTROLLERS (momentum-capture: the default standing "
                            "controller; approach2: the thesis's)")
    sweep.add_argument("--robots", default="huron")
    sweep.add_argument("--directions", default="16",
                       help="a count of evenly spaced directions (16), or angles with a point or a comma (90.0; 0,90) [deg]")
    sweep.add_argument("--forces", default="20:200:10", help="START:STOP:STEP or a list [N]")
    sweep.add_argument("--heights", default="0.1", help="push heights above the hip [m]")
    sweep.add_argument("--durations", default="0.1", help="push durations [s]")
    sweep.add_argument("--faults", default="none", help="comma-separated, of scenarios.sweep.FAULTS")
    sweep.add_argument("--workers", type=int, default=None,
                       help="worker processes of the embedded LocalCluster (default: one per core; 0: this process)")
    sweep.add_argument("--scheduler", default=None, metavar="tcp://HOST:8786", help="an existing dask scheduler")
    sweep.add_argument("--timeout", type=float, default=300.0, help="wall seconds a trial may take before it fails")
    sweep.add_argument("--out", default="out", help="output directory (the table in OUT/sweep/)")
    sweep.set_defaults(func=_sweep)
    soak = sub.add_parser("soak", help="a long run of random pushes: falls, recoveries, foot creep, memory")
    soak.add_argument("--duration", type=float, default=60.0, help="simulated seconds (default 60)")
    soak.add_argument("--seed", type=int, default=0, help="the pushes' seed")
    soak.add_argument("--fraction", type=float, default=0.7,
                      help="the pushes' largest magnitude, as a fraction of the standing maximum in their direction")
    soak.add_argument("--robot", default="huron", help="a robot whose standing maxima are measured (huron, talos_legs)")
    _standing_flags(soak)
    soak.add_argument("--out", default="out", help="output directory")
    soak.set_defaults(func=_soak)
    demo = sub.add_parser("demo", help="standing-balance demo on the model (no simulator)")
    demo.add_argument("--robot", default="huron", choices=["huron", "talos_legs"])
    demo.add_argument("--duration", type=float, default=2.0)
    demo.add_argument("--solver", choices=["weighted", "cascade"], default="weighted")
    demo.set_defaults(func=_demo)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except WbcError as exc:
        print(f"wbc: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
