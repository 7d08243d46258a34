"""The ``s2g-bench`` command line."""

from __future__ import annotations

import argparse
import errno
import sys
from typing import NoReturn

from s2g_bench.argtypes import (
    choice,
    ensure_output_dir,
    int_range,
    output_dir,
    positive_int,
    seed_int,
)

# Errors about a file or folder (missing, a file where a folder should be, no permission, a
# read-only or full disk): the user's paths, reported in a line. Other OSErrors keep tracebacks.
_PATH_ERRNOS = {
    errno.ENOENT,
    errno.EACCES,
    errno.EPERM,
    errno.EISDIR,
    errno.ENOTDIR,
    errno.EEXIST,
    errno.EROFS,
    errno.ENOSPC,
    errno.EDQUOT,
    errno.ENAMETOOLONG,
    errno.ENOTEMPTY,
}


def _cmd_oracle(args: argparse.Namespace) -> int:
    from s2g_bench.bench.oracle import run_oracle

    lines = []
    for env_id in args.env:
        for split in args.split:
            report = run_oracle(env_id, args.episodes, args.seed, split, args.resolution)
            lines.append(report.line())
            print(lines[-1], flush=True)
    return 0


def _cmd_main(args: argparse.Namespace) -> int:
    """The README's main job on the shipped defaults: the ``quick`` benchmark suite."""
    return main(["evaluate", "--suite", "quick", "--out", "out/quick"])


def _cmd_record(args: argparse.Namespace) -> int:
    from s2g_bench.viz.record import record_oracle_episodes

    ensure_output_dir(args.out)
    paths = record_oracle_episodes(args.env, args.episodes, args.seed, args.out)
    for path in paths:
        print(path)
    return 0


class Parser(argparse.ArgumentParser):
    """An argparse parser whose errors are one line: ``PROG: error: MESSAGE`` (exit 2)."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    from s2g_bench.envs.registration import ALL_ENVS

    parser = Parser(prog="s2g-bench", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    env_id = choice(ALL_ENVS, "env")

    p = sub.add_parser("main", help="the main job: evaluate --suite quick --out out/quick")
    p.set_defaults(func=_cmd_main)

    p = sub.add_parser("oracle", help="success rates of the scripted ground-truth oracle")
    p.add_argument("--env", nargs="+", type=env_id, default=["S2G-SingleObject-v0"])
    p.add_argument("--split", nargs="+", default=["seen"], choices=["seen", "unseen", "all"])
    p.add_argument("--episodes", type=positive_int, default=200)
    p.add_argument("--seed", type=seed_int, default=0)
    p.add_argument("--resolution", type=int_range(16, 1024), default=224, help="pixels a side")
    p.set_defaults(func=_cmd_oracle)

    p = sub.add_parser("record", help="write Rerun recordings of oracle episodes")
    p.add_argument("--env", type=env_id, default="S2G-SingleObject-v0")
    p.add_argument("--episodes", type=positive_int, default=1)
    p.add_argument("--seed", type=seed_int, default=0)
    p.add_argument("--out", type=output_dir, default="recordings")
    p.set_defaults(func=_cmd_record)

    from s2g_bench.bench.cli import add_subcommands as add_bench
    from s2g_bench.data.cli import add_subcommands as add_data
    from s2g_bench.speech.cli import add_subcommands as add_speech
    from s2g_bench.student.cli import add_subcommands as add_student
    from s2g_bench.train.cli import add_subcommands as add_train

    for add in (add_speech, add_data, add_train, add_student, add_bench):
        add(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    import s2g_bench  # noqa: F401  (sets MUJOCO_GL and registers the envs)
    from s2g_bench.errors import S2GError

    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exc:  # --help (0) or a bad argument (2, its line printed)
        return exc.code if isinstance(exc.code, int) else 2
    args.argv = argv  # what cards record as the command that made them
    try:
        return int(args.func(args) or 0)
    except S2GError as exc:  # the package's own errors say what is wrong: no traceback
        print(f"s2g-bench {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        if exc.errno not in _PATH_ERRNOS or exc.filename is None:
            raise  # not about a path the user gave: a bug, keep its traceback
        print(f"s2g-bench {args.command}: error: {exc.filename}: {exc.strerror}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
