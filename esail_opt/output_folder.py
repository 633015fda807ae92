"""Output folders that hold one run's files: checked before the work, replaced only by a run that succeeds.

A command's ``--out DIR`` is an :class:`OutputFolder`. Before any work, :meth:`OutputFolder.check`
refuses a path that is a file, a folder that holds files esail_opt did not write there, or one
written by another command; so a mistake costs nothing. The run writes its files into a staging
folder beside DIR (:meth:`OutputFolder.writing`); only when it succeeds are they moved into DIR, and
the files of the run before (those its manifest lists, say an earlier sweep's plan files) removed.
A run that fails writes nothing over earlier results. The manifest (:data:`MANIFEST`) names the
command, the esail_opt version and the files.
"""

from __future__ import annotations

import contextlib
import fnmatch
import json
import os
import shutil
import tempfile
import time
from pathlib import Path

from esail_opt import __version__
from esail_opt.errors import EsailError
from esail_opt.io_atomic import write_text_atomic

MANIFEST = ".esail_opt_output.json"


class OutputFolder:
    """The ``--out`` folder of one command.

    Parameters
    ----------
    path
        The folder.
    command
        The command that owns it (``solve``, ``sweep``, ``navigate``, ...): another command's folder is refused.
    known
        File-name patterns an older esail_opt wrote for this command without a manifest (they count as its own).
    """

    def __init__(self, path: str | Path, command: str, known: tuple[str, ...] = ()):
        self.path = Path(path)
        self.command = command
        self.known = known

    def _previous(self) -> list[str]:
        """The entries of the folder the previous run of this command wrote (refusing anything else)."""
        d = self.path
        if d.exists() and not d.is_dir():
            raise EsailError(f"--out {d}: is a file, not a folder; give a folder for the results")
        if not d.exists():
            return []
        entries = sorted(p.name for p in d.iterdir())
        manifest = d / MANIFEST
        if manifest.is_file():
            try:
                data = json.loads(manifest.read_text(encoding="utf-8"))
                owner, files = data["command"], list(data["files"])
            except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError):
                raise EsailError(
                    f"--out {d}: its {MANIFEST} is unreadable; give another folder, or remove the "
                    "folder to start afresh"
                ) from None
            if owner != self.command:
                raise EsailError(
                    f"--out {d}: holds the results of `esail-opt {owner}`; give another folder for "
                    f"`esail-opt {self.command}`"
                )
            ours = set(files) | {MANIFEST}
        else:
            ours = {e for e in entries if any(fnmatch.fnmatch(e, k) for k in self.known)}
        foreign = [e for e in entries if e not in ours]
        if foreign:
            shown = ", ".join(foreign[:3]) + (f" and {len(foreign) - 3} more" if len(foreign) > 3 else "")
            raise EsailError(
                f"--out {d}: holds files esail_opt did not write there ({shown}); give a new or empty "
                "folder, so that nothing of yours is overwritten"
            )
        return [e for e in entries if e != MANIFEST]

    def check(self) -> None:
        """Refuse, before any work, a folder this run may not write (see the module docstring)."""
        self._previous()
        parent = self.path.parent if not self.path.exists() else self.path
        while not parent.exists() and parent != parent.parent:
            parent = parent.parent
        if not os.access(parent, os.W_OK | os.X_OK):
            raise EsailError(f"--out {self.path}: cannot write there ({parent} is not writable)")

    @contextlib.contextmanager
    def writing(self):
        """A staging folder to write the run's files into; moved into place when the block ends without error."""
        previous = self._previous()
        self.path.parent.mkdir(parents=True, exist_ok=True)
        stage = Path(tempfile.mkdtemp(prefix=f".{self.path.name}.new-", dir=self.path.parent))
        try:
            yield stage
        except BaseException:
            shutil.rmtree(stage, ignore_errors=True)
            raise
        self._commit(stage, previous)

    def _commit(self, stage: Path, previous: list[str]) -> None:
        self.path.mkdir(parents=True, exist_ok=True)
        os.chmod(stage, 0o755)
        new = sorted(p.name for p in stage.iterdir())
        trash = Path(tempfile.mkdtemp(prefix=f".{self.path.name}.old-", dir=self.path.parent))
        try:
            for name in previous:  # the earlier run's files leave first (moved aside, then removed)
                if (self.path / name).exists():
                    os.replace(self.path / name, trash / name)
            for name in new:
                os.replace(stage / name, self.path / name)
            write_text_atomic(
                self.path / MANIFEST,
                json.dumps(
                    {
                        "command": self.command,
                        "esail_opt_version": __version__,
                        "written_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
                        "files": new,
                    },
                    indent=1,
                ),
            )
        finally:
            shutil.rmtree(trash, ignore_errors=True)
            shutil.rmtree(stage, ignore_errors=True)

    def final(self, staged: str | Path, stage: Path) -> Path:
        """Where a file written into the staging folder ends up."""
        return self.path / Path(staged).relative_to(stage)


__all__ = ["MANIFEST", "OutputFolder"]
