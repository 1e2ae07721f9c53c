"""`astro-experiments --out DIR [--scenarios FILE] [--scenario NAME]... [--profile thesis] [--seed N] [--force]`

Runs the thesis's chapter 5 programme (SPEC §6) in the simulator, or the programme a
user's ``--scenarios FILE`` defines (the same schema, docs/scenarios.md), judges every
SPEC §5 target it has the runs for (from a user's file: only runs defined as the thesis
programme defines them), and writes DIR/report.md with figures, naming the programme
file and its SHA-256.  User errors print one
line and exit with status 2; an existing report is never replaced without --force.  A file
that cannot be written (a full disk) is one line naming it and what was written, status 1;
Ctrl-C (130) and SIGTERM (143) say what was written; either way the folders this run
created are removed again if they are still empty.
"""

from __future__ import annotations

import argparse
import errno
import signal
import sys
import time

from astro.cli_support import ExitingParser

PROFILES = ("thesis",)


# The experiment tools' parser: an error is one clear line and exit status 2 (no usage
# dump); ``main`` still returns its status, so a test can call it.
_Parser = ExitingParser


class Progress:
    """A text progress bar on stderr (no dependency): on a TTY one line redrawn in place;
    otherwise (a log, a pipe) one plain line per finished run, with no carriage returns."""

    def __init__(self, total: int, stream=None, width: int = 30):
        self.total, self.done, self.width = max(total, 1), 0, width
        self.stream = stream or sys.stderr
        self.t0 = time.monotonic()

    def __call__(self, name: str) -> None:
        self.done += 1
        frac = self.done / self.total
        bar = "#" * int(frac * self.width)
        tty = getattr(self.stream, "isatty", lambda: False)()
        line = (f"[{bar:<{self.width}}] {self.done}/{self.total} {name:<28.28} "
                f"{time.monotonic() - self.t0:5.1f} s")
        self.stream.write(("\r" + line) if tty else (line + "\n"))
        if tty and self.done == self.total:
            self.stream.write("\n")
        self.stream.flush()


def seed_value(s: str, name: str = "--seed") -> int:
    """A plant seed from the command line, 0..2**32−1; ValueError naming ``name``."""
    try:
        v = int(s)
    except ValueError:
        raise ValueError(f"{name} must be an integer, got {s!r}") from None
    if not 0 <= v < 2**32:
        raise ValueError(f"{name} must be in 0..{2**32 - 1}, got {v}")
    return v


def _seed(s: str) -> int:
    try:
        return seed_value(s)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _dangling(path) -> bool:
    """Whether ``path`` is a symbolic link to nothing (no folder can be made in its place)."""
    return path.is_symlink() and not path.exists()


def _check_out(out) -> None:
    """--out must be (or be creatable as) a directory whose report.md is not a directory."""
    if _dangling(out):
        raise ValueError(f"--out {out} is a symbolic link to nothing, not a directory")
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {out} is not a directory")
    for parent in out.parents:
        if _dangling(parent):
            raise ValueError(f"--out {out}: {parent} is a symbolic link to nothing, "
                             "not a directory")
        if parent.exists():
            if not parent.is_dir():
                raise ValueError(f"--out {out}: {parent} is a file, not a directory")
            break
    if (out / "report.md").is_dir():
        raise ValueError(f"--out {out}: {out / 'report.md'} is a directory, not the report")
    figures = out / "figures"
    if _dangling(figures):
        raise ValueError(f"--out {out}: {figures} is a symbolic link to nothing, "
                         "not the figures' folder")
    if figures.exists() and not figures.is_dir():
        raise ValueError(f"--out {out}: {figures} is a file, not the figures' folder")


# mkdir's refusals that mean the folder it was to be made in cannot be written
_NOT_WRITABLE = (errno.EACCES, errno.EPERM, errno.EROFS)


def _make_out(out, created) -> None:
    """Create --out and its figures/ (``created``: those missing, ``_missing_dirs``) and
    prove a file can be written there, before anything is flown: a run's work is not lost to
    a folder that turns out unwritable at the end. On a refusal the folders made here are
    removed again and the message names the folder that could not be made, or written."""
    from astro.station.datafile import folder_problem

    try:
        for folder in reversed(created):  # shallowest first
            try:
                folder.mkdir()
            except FileExistsError:  # made meanwhile (another run): fine if a folder
                if not folder.is_dir():
                    raise
            except OSError as e:
                reason = e.strerror or str(e)
                if e.errno in _NOT_WRITABLE:
                    reason = f"{folder.parent} is not writable ({reason})"
                what = "it" if folder == out else str(folder)
                raise ValueError(f"--out {out}: cannot create {what}: {reason}") from None
        for folder in (out, out / "figures"):
            problem = folder_problem(str(folder))
            if problem:
                raise ValueError(f"--out {out}: {folder} {problem}")
    except BaseException:
        _remove_empty(created)
        raise


def _missing_dirs(out) -> list:
    """The folders ``_make_out`` would create for ``out`` (out/figures, out and any missing
    parents), deepest first: those an interrupted run removes again if they are empty."""
    missing = [p for p in (out / "figures", out, *out.parents) if not p.exists()]
    return sorted(missing, key=lambda p: len(p.parts), reverse=True)


def _remove_empty(created) -> None:
    """Remove the folders this run created (deepest first) that are still empty."""
    for folder in created:
        try:
            folder.rmdir()  # only an empty one: a folder holding anything stays
        except OSError:
            pass


def _file_state(path):
    """What identifies the file at ``path`` (None if nothing): an atomic write changes it."""
    try:
        st = path.lstat()
    except OSError:
        return None
    return (st.st_ino, st.st_mtime_ns, st.st_size)


def _stopped(out, planned, before, created) -> str:
    """After a run stopped part way (Ctrl-C, SIGTERM, a file that could not be written):
    remove the folders this run created that are still empty and say which of the planned
    files it wrote (each is whole: written atomically): "nothing written" or "wrote
    figures/roll_step.png in DIR but not report.md"."""
    _remove_empty(created)
    written = [rel for rel in planned if _file_state(out / rel) != before.get(rel)]
    if not written:
        return "nothing written"
    shown = ", ".join(written[:4]) + (f" and {len(written) - 4} more" if len(written) > 4 else "")
    return (f"wrote {shown} in {out}"
            + ("" if "report.md" in written else " but not report.md"))


class _Terminated(KeyboardInterrupt):
    """SIGTERM, raised where the program is so that it takes Ctrl-C's path."""


def _on_sigterm(signum, frame):
    raise _Terminated


def _catch_sigterm():
    """Make SIGTERM take Ctrl-C's path (message, clean-up); the handler it replaces, to be
    put back, or None where none can be set (not the main thread)."""
    try:
        return signal.signal(signal.SIGTERM, _on_sigterm)
    except (ValueError, OSError, AttributeError):
        return None


def main(argv=None) -> int:
    from pathlib import Path

    from astro.atomic import WriteFailed
    from astro.cli_support import OutputError, output_failed, tolerant_output, write_output

    from . import backend, report, run, scenarios

    tolerant_output()  # the target table's en dashes on an ASCII or latin-1 stdout
    ap = _Parser(prog="astro-experiments", description=__doc__.splitlines()[0])
    ap.add_argument("--out", help="directory for report.md and figures/ (required)")
    ap.add_argument("--scenarios", metavar="FILE",
                    help="fly the programme this TOML file defines (schema: docs/scenarios.md) "
                         "instead of the thesis's built-in one")
    ap.add_argument("--scenario", action="append", metavar="NAME",
                    help="run only this scenario, sweep or sweep member such as pd_sweep_d_12 "
                         "(repeatable; default: all)")
    ap.add_argument("--profile", default="thesis", help="controller profile (default thesis)")
    ap.add_argument("--seed", type=_seed, default=0, help="plant seed (default 0)")
    ap.add_argument("--params", metavar="TOML",
                    help="plant parameter overrides (default: the committed fitted set)")
    ap.add_argument("--defaults", action="store_true",
                    help="fly the plant's own defaults instead of the fitted set")
    ap.add_argument("--force", action="store_true", help="replace an existing report")
    ap.add_argument("--list", action="store_true", help="list scenario and sweep names, then exit")
    args = ap.parse_args(argv)

    out, planned, before, created = None, [], {}, []  # what a Ctrl-C has to account for
    saved_sigterm = _catch_sigterm()
    try:
        if args.scenarios == "":  # no file named: not "the built-in programme"
            raise ValueError(f"--scenarios must name a TOML file, got {args.scenarios!r}")
        # a user's file: every problem in it is one line naming it, before --out is made
        prog = scenarios.thesis() if args.scenarios is None else scenarios.load(args.scenarios)
        if args.list:
            names = [scn.name for scn in prog.scenarios]
            for sw in prog.sweeps:  # a sweep, then each of its runs (also runnable alone)
                names += [sw.name] + [f"  {mm.name}" for mm in sw.members]
            write_output("".join(f"{n}\n" for n in names))
            return 0
        if not args.out:
            raise ValueError("--out DIR is required")
        if args.profile not in PROFILES:
            raise ValueError(f"unknown profile {args.profile!r} (known: {', '.join(PROFILES)})")
        names = list(dict.fromkeys(args.scenario)) if args.scenario else None  # each once
        if names:
            known = set(prog.names()) | {r.name for r in prog.all_runs()}
            unknown = [n for n in names if n not in known]
            if unknown:
                raise ValueError(f"unknown scenario {unknown[0]!r} (see --list)")
        out = Path(args.out)
        _check_out(out)
        if args.params is not None and args.defaults:
            raise ValueError("--params and --defaults exclude each other")
        if args.params == "":  # no file named: not "the fitted set"
            raise ValueError(f"--params must name a TOML file, got {args.params!r}")
        params, note = run.resolve_params(args.params, use_defaults=args.defaults)
        # a value the plant refuses: refused before --out is made, naming where it came from
        backend.check_params(params, source=f"--params {args.params}" if args.params else None)
        selected = run.select(prog, names)
        backend.check_starts(selected, params, prog.source if args.scenarios else None)
        # report.md and every figure this selection draws: one that exists (without
        # --force) or is a folder is refused now, not after the runs have been flown
        report.check_free(out, prog, {s.name for s in selected}, force=args.force)
        planned = report.planned_files(prog, {s.name for s in selected})
        before = {rel: _file_state(out / rel) for rel in planned}
        created = _missing_dirs(out)
        _make_out(out, created)
        t0 = time.monotonic()
        runs = run.run_many(selected, seed=args.seed, params=params, profile=args.profile,
                            progress=Progress(len(selected)))
        from .judge import judge, unjudged

        # SPEC §5's bands are the thesis programme's: a user's run is judged only when it
        # is flown as the thesis programme flies the run of that name
        alike = scenarios.runs_flown_alike(prog, scenarios.thesis())
        judged = {n: r for n, r in runs.items() if n in alike}
        results, skipped = judge(judged), unjudged(judged)
        path = report.write(out, prog, runs, results, profile=args.profile, seed=args.seed,
                            params_note=note, force=args.force,
                            runtime_s=time.monotonic() - t0, skipped=skipped)
    except OutputError as exc:  # --list into a closed pipe is no user error
        return output_failed("astro-experiments", exc)
    except WriteFailed as exc:  # a full disk, say: no user error; what was written is named
        sys.stderr.write(f"astro-experiments: error: {exc}; "
                         f"{_stopped(out, planned, before, created)}\n")
        return 1
    except (ValueError, FileExistsError, OSError, run.RunnerUnavailable) as exc:
        sys.stderr.write(f"astro-experiments: error: {exc}\n")
        return 2
    except KeyboardInterrupt as exc:  # Ctrl-C or SIGTERM: no traceback, no empty folders
        if getattr(sys.stderr, "isatty", lambda: False)():
            sys.stderr.write("\n")  # end the progress bar's line
        sys.stderr.write("astro-experiments: interrupted: "
                         f"{_stopped(out, planned, before, created)}\n")
        # 128 + the signal: SIGTERM 143, SIGINT 130
        return 128 + (signal.SIGTERM if isinstance(exc, _Terminated) else signal.SIGINT)
    finally:
        if saved_sigterm is not None:
            signal.signal(signal.SIGTERM, saved_sigterm)
    why = ("runs not selected or not defined as in the thesis programme"
           if not prog.is_thesis else "runs not selected")
    not_judged = f"{len(skipped)} not judged ({why}); " if skipped else ""
    try:  # the report is written: output that fails now loses only this summary
        write_output(f"{report.table_text(results, skipped)}\n"
                     f"{sum(ok for *_, ok in results)} of {len(results)} targets in band; "
                     f"{not_judged}report: {path} ({time.monotonic() - t0:.1f} s in all)\n")
    except OutputError as exc:
        return output_failed("astro-experiments", exc)
    return 0


if __name__ == "__main__":
    sys.exit(main())
