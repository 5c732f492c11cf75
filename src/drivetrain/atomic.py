"""Atomic file writing: the final name holds the whole file, or nothing is written there.

    with atomic_path("results.csv") as temporary:
        write_everything_to(temporary)

The content goes to a temporary file in the same directory (``<name>.tmp<process id>``), which
replaces the final name only when it is complete and closed (a rename within one directory is
atomic).  On any failure - a full disk, a writer's error, KeyboardInterrupt on SIGINT, or the
exception the command line raises on SIGTERM - the temporary file is removed and the final
name is left as it was.
"""

import contextlib
import errno
import os


@contextlib.contextmanager
def atomic_path(path):
    """Yield a temporary path to write to; it becomes ``path`` when the block ends normally."""
    final = os.fspath(path)
    if os.path.isdir(final):
        raise IsADirectoryError(errno.EISDIR, "is a directory, not a file name", final)
    temporary = f"{final}.tmp{os.getpid()}"
    try:
        yield temporary
        os.replace(temporary, final)
    except BaseException:
        with contextlib.suppress(OSError):
            os.remove(temporary)
        raise
