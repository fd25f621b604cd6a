"""The ``cpgmlp`` command: write the robot, count parameters, train, evaluate, check and
evaluate robustly."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from cpgmlp.robot import DEFAULT_SERVO, SERVO_SETS, servo_set
from cpgmlp.simulation import rewards
from cpgmlp.simulation.gl import RenderingUnavailable
from cpgmlp.simulation.quirks import DEFAULT_QUIRK_SET, QUIRK_SETS
from cpgmlp.train import REVIEWER_ROOT
from cpgmlp.training import run_list
from cpgmlp.training.trainers import PAPER_TRAINERS, TRAINERS
from cpgmlp.training.trainers import get as get_trainer
from cpgmlp.training.trainers.base import RunSpec


class UsageError(ValueError):
    """Bad input from the user: reported in one line, exit status 2."""


@contextmanager
def _bad_input() -> Iterator[None]:
    """Treat a ``ValueError`` raised inside as bad input: the package's validation (of a reward,
    architecture, seed, budget, run folder or champion file) names the bad value."""
    try:
        yield
    except UsageError:
        raise
    except ValueError as error:
        raise UsageError(str(error)) from error


def _robot(args: argparse.Namespace) -> None:
    from cpgmlp.robot import write_xml

    print(f"wrote {write_xml(args.xml, servo=args.servo or DEFAULT_SERVO)}")


def _render(args: argparse.Namespace) -> None:
    from cpgmlp.analysis.gait_files import GAIT_MEDIA

    media = [name for name in GAIT_MEDIA if getattr(args, name) is not None]
    if args.run_dir is None and (args.out is None or media):
        raise UsageError("give --out FILE (the robot figure) or RUN_DIR with --video, "
                         "--filmstrip or --feet")
    if args.run_dir is not None and (args.out is not None or not media):
        raise UsageError("RUN_DIR takes --video, --filmstrip or --feet (--out is the robot "
                         "figure)")
    if args.run_dir is None:
        from cpgmlp.simulation.render import save_robot_figure

        for path in save_robot_figure(args.out, args.width or 800, args.height or 600):
            print(f"wrote {path}")
    else:
        _render_run(args)


def _render_run(args: argparse.Namespace) -> None:
    """The gait pictures of a finished run: the feet figure, then the filmstrip and the video
    of its replayed champion."""
    from cpgmlp.evaluation import gait_media
    from cpgmlp.simulation.gl import require_rendering

    with _bad_input():
        if args.feet is not None:
            print(f"wrote {gait_media.save_feet_figure(args.run_dir, args.feet)}")
        if args.video is None and args.filmstrip is None:
            return
        require_rendering()
        replay = gait_media.replay_gait(args.run_dir)
    if args.filmstrip is not None:
        print(f"wrote {gait_media.save_filmstrip(replay, args.filmstrip)}")
    if args.video is not None:
        video = gait_media.write_video(replay, args.video, args.width or 640, args.height or 480)
        print(f"wrote {video}")


def _params(args: argparse.Namespace) -> None:
    from cpgmlp.training.conditions import conditions_json, format_table1

    if args.json:
        print(json.dumps(conditions_json(), indent=1))
    else:
        print(format_table1())


def _load_npy(path: Path, what: str) -> np.ndarray:
    try:
        array = np.load(path, allow_pickle=False)
    except (OSError, ValueError) as error:
        raise UsageError(f"cannot read {what} file {str(path)!r}: {error}") from None
    if not np.issubdtype(array.dtype, np.number):
        raise UsageError(f"{what} in {str(path)!r} are {array.dtype}, not numbers")
    array = array.astype(float)
    if not np.isfinite(array).all():
        where = tuple(int(i) for i in np.argwhere(~np.isfinite(array))[0])
        raise UsageError(f"{what} in {str(path)!r} have a non-finite value at index {where}")
    return array


def _load_actions(path: Path) -> np.ndarray:
    from cpgmlp.simulation.episode import EPISODE_STEPS, NUM_HINGES

    actions = _load_npy(path, "actions")
    expected = (EPISODE_STEPS, NUM_HINGES)
    if actions.shape != expected:
        raise UsageError(
            f"actions in {str(path)!r} have shape {actions.shape}, expected {expected}"
        )
    return actions


def _replay_run(run: Path, servo: str | None):
    """The final episode of a finished run's champion, replayed (on ``servo``, if given; on its
    own servo setting checked to be its recorded episode bit for bit)."""
    from cpgmlp.evaluation.champion import replay, verified_replay
    from cpgmlp.training.run_folder import RunRecord

    with _bad_input():
        record = RunRecord.load(run)
    if servo is not None and servo != record.servo:
        print(f"cpgmlp evaluate: warning: --servo {servo} changes the physics: {run} was trained "
              f"with the {record.servo!r} servo set", file=sys.stderr)
        with _bad_input():
            return replay(record, servo)
    with _bad_input():
        return verified_replay(record)


def _evaluate(args: argparse.Namespace) -> None:
    from cpgmlp.robot import build_model

    names = args.reward or list(rewards.REWARDS)
    sources = [args.run_dir is not None, args.actions is not None, args.genome is not None]
    if sum(sources) != 1:
        raise UsageError("give exactly one of RUN_DIR, --actions FILE or --arch A --genome FILE")
    if args.run_dir is not None:
        episode = _replay_run(args.run_dir, args.servo)
    elif args.actions is not None:
        from cpgmlp.simulation.physics import SpiderSim
        from cpgmlp.simulation.rollout import rollout

        episode = rollout(_load_actions(args.actions), SpiderSim(servo=args.servo or DEFAULT_SERVO))
    else:
        from cpgmlp.controllers import architecture
        from cpgmlp.training.trainers.cma import evaluate_genomes

        if args.arch is None:
            raise UsageError("--genome needs --arch")
        with _bad_input():
            controller = architecture(args.arch)
        genome = _load_npy(args.genome, "genome")
        if genome.shape != (controller.num_params,):
            raise UsageError(f"genome in {str(args.genome)!r} has shape {genome.shape}, "
                             f"expected ({controller.num_params},) for {args.arch}")
        model = build_model(args.servo or DEFAULT_SERVO)
        episode = evaluate_genomes(controller, genome, model)[0]
    metrics = {name: rewards.episodic(name, episode) for name in names}
    if args.json:
        print(json.dumps(metrics))
    else:
        for name, value in metrics.items():
            print(f"{name:8s} {value: .6f}")


def _check(args: argparse.Namespace) -> None:
    from cpgmlp.evaluation.champion import add_missing_checks, add_physics_checks, reevaluate
    from cpgmlp.evaluation.diagnostics import checked_rollout
    from cpgmlp.simulation.physics import SpiderSim
    from cpgmlp.training.run_folder import RunRecord
    from cpgmlp.training.trainers import get

    for run in args.run_dirs:
        with _bad_input():
            if args.reevaluate:
                reevaluate(run)
                checks = RunRecord.load(run).physics_checks
            elif args.write:
                checks = add_physics_checks(run)
            elif args.add_missing:
                checks = add_missing_checks(run)
            else:
                record = RunRecord.load(run)
                policy = get(record.trainer).champion_policy(record.folder, record.arch)
                checks = checked_rollout(policy, SpiderSim(servo=record.servo_constants))[1]
        if args.json:
            print(json.dumps({"run": str(run), **checks}))
        else:
            print(f"{run}: {', '.join(checks['flags']) or 'plausible'} (penetration "
                  f"{checks['max_penetration_m']:.4f} m, core up to "
                  f"{checks['max_core_height_m']:.3f} m, tilted up to "
                  f"{checks['max_tilt_deg']:.0f}°, speed {checks['mean_speed_m_s']:.3f} "
                  f"m/s, peak {checks['max_step_speed_m_s']:.2f} m/s)")


def _robust(args: argparse.Namespace) -> None:
    from cpgmlp.evaluation.robust import add_robust_evaluation, evaluate_run
    from cpgmlp.training.run_folder import RunRecord

    for run in args.run_dirs:
        with _bad_input():
            record = RunRecord.load(run)
            block = add_robust_evaluation(run) if args.write else evaluate_run(record)
        reward = record.reward
        if args.json:
            print(json.dumps({"run": str(run), **block}))
        else:
            stats = block["statistics"]["dt"][reward]
            kept = block["retention"]
            print(f"{run}: {reward} recorded {record.metrics[reward]:.4g}, robust "
                  f"{stats['median']:.4g} (quartiles {stats['q1']:.4g} to {stats['q3']:.4g}"
                  + (f", keeps {kept:.0%}" if kept is not None else "") + "): "
                  f"{', '.join(block['marks']) or 'robust'}")


def _calibration(args: argparse.Namespace) -> None:
    from cpgmlp.analysis.screen import identify_servo, markdown
    from cpgmlp.evaluation.calibration_runs import load_calibration_runs, transfer

    with _bad_input():
        runs = load_calibration_runs(args.root)
    print(markdown(identify_servo(runs)))
    if args.transfer or args.transfer_table:
        replayed = transfer(runs)
        print()
        print("Each champion replayed on every documented servo set (median over seeds of the "
              "reward it was trained on):")
        print(replayed.to_markdown(index=False, floatfmt=".3g"))
        if args.transfer_table:
            from cpgmlp.analysis import write_table

            write_table(replayed, args.transfer_table, "calibration_transfer")
    if args.study:
        _nine_cells(args.study)


def _nine_cells(config_path: Path) -> None:
    """The nine champion cells of a study config and of its ``other_settings`` against the
    paper's, per servo setting, with each setting's outcome, and each other setting against
    the study's on the same seeds (docs/methods.md §11.5)."""
    import pandas as pd

    from cpgmlp import workflow
    from cpgmlp.analysis import collect_runs
    from cpgmlp.analysis.labels import GROUPS
    from cpgmlp.analysis.robots import cell_fits, paired_outcomes, setting_outcomes
    from cpgmlp.training.configs import load_config

    with _bad_input():
        study = load_config(config_path)
        tables = []
        for config in [study, *map(load_config, study.get("other_settings", []))]:
            runs = run_list.finished_runs(workflow.check_config(config), config["data_root"])
            tables.append(collect_runs([run.folder(config["data_root"]) for run in runs],
                                       identification_root=config.get("calibration_root")))
        study_servo = study["servo"]
        runs = pd.concat(tables, ignore_index=True)
    runs = runs[runs["group"].isin(GROUPS)]
    fits = cell_fits(runs)
    print()
    print("The paper's nine champion cells on each servo setting (docs/methods.md §11.5):")
    print(fits.drop(columns=["scale"]).to_markdown(index=False, floatfmt=".3g"))
    print()
    print(setting_outcomes(fits).to_markdown(index=False))
    print()
    print("Each other setting against the study's on the seeds both have run, without the "
          "study's fitted runs:")
    print(paired_outcomes(runs, study_servo).to_markdown(index=False))


def _train(args: argparse.Namespace) -> None:
    from cpgmlp.train import prepare_run, train_run
    from cpgmlp.training.claim import RunClaimedError
    from cpgmlp.training.run_folder import RunFolderError

    with _bad_input():
        spec, out = prepare_run(args.reward, args.trainer, args.arch, args.seed, args.budget,
                                args.quirk_set, args.servo, args.out, workers=args.workers,
                                checkpoint_every=args.checkpoint_every)
    progress = sys.stderr.isatty() if args.progress is None else args.progress
    try:
        out = train_run(spec, out, progress=progress)
    except (RunClaimedError, RunFolderError) as error:  # a folder's file, named with what to do
        raise UsageError(str(error)) from None
    print(f"finished {out}")


def _servo_setting(text: str) -> str:
    """``text`` if it names a servo setting (:func:`cpgmlp.robot.servo_set`)."""
    try:
        servo_set(text)
    except ValueError as error:
        raise argparse.ArgumentTypeError(str(error)) from None
    return text


class _Parser(argparse.ArgumentParser):
    """argparse with its errors in one line, as every other bad input."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message}\n")


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="cpgmlp", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    servo = {"type": _servo_setting, "default": None, "metavar": "SETTING",
             "help": f"servo setting: {', '.join(SERVO_SETS)} or kp<kp>-kv<kv>-arm<armature> "
                     f"(default {DEFAULT_SERVO!r}; evaluate: the run's own)"}

    robot = commands.add_parser("robot", help="write the spider45 model as MJCF")
    robot.add_argument("--xml", type=Path, required=True, help="output MJCF path")
    robot.add_argument("--servo", **servo)
    robot.set_defaults(run=_robot)

    render = commands.add_parser(
        "render", help="the robot picture (Figure 1, --out), or a run's gait pictures")
    render.add_argument("run_dir", nargs="?", type=Path, metavar="RUN_DIR",
                        help="a finished run folder whose champion's final episode to picture")
    render.add_argument("--out", type=Path, help="the robot picture's path (.png and .pdf)")
    render.add_argument("--video", type=Path, help="RUN_DIR's episode as MP4 (20 frames/s)")
    render.add_argument("--filmstrip", type=Path, help="6 frames of RUN_DIR's episode (PNG)")
    render.add_argument("--feet", type=Path,
                        help="RUN_DIR's foot heights with their fitted sinusoids (PNG)")
    render.add_argument("--width", type=int,
                        help="pixels (default 800 for the robot picture, 640 for the video)")
    render.add_argument("--height", type=int,
                        help="pixels (default 600 for the robot picture, 480 for the video)")
    render.set_defaults(run=_render)

    params = commands.add_parser("params", help="the paper's Table 1: parameters per condition")
    params.add_argument("--json", action="store_true", help="every condition with its count")
    params.set_defaults(run=_params)

    train = commands.add_parser("train", help="train one condition into a run folder")
    train.add_argument("--reward", required=True, choices=rewards.REWARDS)
    train.add_argument("--trainer", required=True, choices=TRAINERS)
    train.add_argument("--arch", required=True, help="cpg-<k> or mlp-<d>-<w>")
    train.add_argument("--seed", type=int, required=True, help="integer >= 1")
    budgets = " or ".join(f"{get_trainer(name).unit} ({name}, default "
                          f"{get_trainer(name).default_budget})" for name in PAPER_TRAINERS)
    train.add_argument("--budget", type=int, help=f"{budgets}: the paper's")
    train.add_argument("--quirk-set", choices=sorted(QUIRK_SETS),
                       help="the released code's quirks: paper (all on) or corrected (all off) "
                            f"(default {DEFAULT_QUIRK_SET})")
    train.add_argument("--servo", **servo)
    train.add_argument("--workers", type=int,
                       help=f"threads evaluating CMA-ES (default {RunSpec.workers})")
    train.add_argument("--checkpoint-every", type=int, help="CMA-ES generations between "
                       f"checkpoints (default {RunSpec.checkpoint_every})")
    train.add_argument("--out", type=Path, help="the run folder to create (default "
                       f"{REVIEWER_ROOT}/<quirk-set>-<servo>-<budget>/<reward>/<trainer>-<arch>/"
                       "seed-<seed>)")
    train.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                       help="progress bar (default: when stderr is a terminal)")
    train.set_defaults(run=_train)

    evaluate = commands.add_parser("evaluate", help="episodic rewards of one episode")
    evaluate.add_argument("run_dir", nargs="?", type=Path, metavar="RUN_DIR",
                          help="a finished run folder to replay")
    evaluate.add_argument("--actions", type=Path,
                          help="a (200, 8) .npy open-loop action sequence (clipped to [-1, 1])")
    evaluate.add_argument("--arch", help="architecture of --genome, e.g. cpg-4 or mlp-1-8")
    evaluate.add_argument("--genome", type=Path, help="a CMA-ES genome (.npy)")
    evaluate.add_argument("--reward", action="append", choices=rewards.REWARDS,
                          help="reward to report; repeatable (default: all three)")
    evaluate.add_argument("--servo", **servo)
    evaluate.add_argument("--json", action="store_true", help="print one JSON object")
    evaluate.set_defaults(run=_evaluate)
    check = commands.add_parser("check", help="physics checks of finished runs' champions")
    check.add_argument("run_dirs", nargs="+", type=Path, metavar="RUN_DIR")
    writes = check.add_mutually_exclusive_group()
    writes.add_argument("--write", action="store_true",
                        help="write this version's checks into summary.json, replacing older "
                             "ones (after checking that the champion replays to the recorded "
                             "metrics)")
    writes.add_argument("--add-missing", action="store_true",
                        help="add to summary.json only the checks it lacks that one replay at "
                             "the recorded timestep gives (the core's tilt), keeping every "
                             "stored value (after checking that the replay is the recorded "
                             "episode)")
    writes.add_argument("--reevaluate", action="store_true",
                        help="evaluate the champion again with this version and rewrite its "
                             "final episode, metrics and checks (the replaced metrics are kept)")
    check.add_argument("--json", action="store_true", help="one JSON object per run")
    check.set_defaults(run=_check)

    robust = commands.add_parser(
        "robust", help="robust evaluation of finished runs' champions: replayed from "
                       "imperceptibly perturbed spawn states (docs/methods.md §10.4)")
    robust.add_argument("run_dirs", nargs="+", type=Path, metavar="RUN_DIR")
    robust.add_argument("--write", action="store_true",
                        help="write the evaluation into summary.json as 'robust', replacing an "
                             "older one")
    robust.add_argument("--json", action="store_true", help="one JSON object per run")
    robust.set_defaults(run=_robust)

    calibrate = commands.add_parser(
        "calibration", help="the servo identification: each setting's runs tested against the "
                            "paper's cells, and its outcome")
    calibrate.add_argument("root", type=Path, nargs="?", default=Path("results/calibration"),
                           help="folder of <servo>/runs/... (default: results/calibration)")
    calibrate.add_argument("--transfer", action="store_true",
                           help="also replay every champion on every servo set (seconds per run)")
    calibrate.add_argument("--transfer-table", type=Path, metavar="DIR",
                           help="also write that table to DIR/calibration_transfer.csv and .tex")
    calibrate.add_argument("--study", type=Path, metavar="CONFIG",
                           help="also the paper's nine champion cells of CONFIG's runs and of "
                                "its other_settings' on each servo setting, with each setting's "
                                "outcome, also on the seeds it shares with the study's "
                                "(e.g. config/results.yaml)")
    calibrate.set_defaults(run=_calibration)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``cpgmlp`` console script: 0 on success, 2 for bad input (one line),
    1 for a failure to write or to render (one line); any other error keeps its traceback."""
    try:
        args = _parser().parse_args(argv)
    except SystemExit as exit_:
        return int(exit_.code or 0)
    try:
        args.run(args)
    except UsageError as error:
        print(f"cpgmlp {args.command}: error: {error}", file=sys.stderr)
        return 2
    except (OSError, RenderingUnavailable) as error:  # unwritable folder, full disk, no GL
        print(f"cpgmlp {args.command}: error: {error}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
