"""Progress reporting of long calls: a tqdm bar where tqdm is installed, a callback otherwise."""

from __future__ import annotations

from typing import Callable, Optional, Union

Progress = Union[None, bool, Callable[[int, int], object]]


class _Bar:
    """A tqdm bar driven by ``(done, total)`` calls from the native module."""

    def __init__(self, unit: str, desc: str) -> None:
        from tqdm.auto import tqdm

        self._bar = tqdm(total=None, unit=unit, desc=desc, leave=False)
        self._done = 0

    def __call__(self, done: int, total: int) -> None:
        if self._bar.total != total:
            self._bar.total = total
        self._bar.update(done - self._done)
        self._done = done

    def close(self) -> None:
        self._bar.close()


class progress_for:
    """Context manager: the callback to hand to the native module for ``progress``.

    ``progress`` is ``None`` (a tqdm bar when tqdm is installed, else nothing), ``False``
    (nothing), ``True`` (a tqdm bar; tqdm must be installed) or a callable
    ``progress(done, total)``.
    """

    def __init__(self, progress: Progress, unit: str, desc: str) -> None:
        self._bar: Optional[_Bar] = None
        self.callback: Optional[Callable[[int, int], object]] = None
        if callable(progress):
            self.callback = progress
        elif progress is None or progress is True:
            try:
                self._bar = _Bar(unit, desc)
            except ImportError:
                if progress is True:
                    raise
            self.callback = self._bar

    def __enter__(self) -> Optional[Callable[[int, int], object]]:
        return self.callback

    def __exit__(self, *exc: object) -> None:
        if self._bar is not None:
            self._bar.close()
