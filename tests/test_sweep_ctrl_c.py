"""A Ctrl-C that Python swallows is not lost: the sweep command stops at the next chunk.

Python raises `KeyboardInterrupt` at whatever the main thread runs; in a finaliser (dask's
``Future.__del__`` during garbage collection) it is printed as "Exception ignored" and dropped.
That is what made the LocalCluster Ctrl-C test fail now and then: the sweep ran to its end.
"""

from __future__ import annotations

import gc
import os
import signal
import sys

import pytest

from mcdpr.cli.sweep import _CtrlC


class _SignalledInFinaliser:
    def __del__(self):
        os.kill(os.getpid(), signal.SIGINT)  # the handler runs here, inside the finaliser


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_a_ctrl_c_swallowed_by_a_finaliser_stops_at_the_next_chunk(monkeypatch):
    calls, swallowed = [], []
    monkeypatch.setattr(sys, "unraisablehook", lambda info: swallowed.append(info.exc_type))
    with _CtrlC() as ctrl_c:
        progress = ctrl_c.checked(lambda done, total: calls.append(done))
        progress(1, 3)
        obj = _SignalledInFinaliser()
        del obj  # the KeyboardInterrupt is raised in __del__ and ignored by Python
        gc.collect()
        assert swallowed == [KeyboardInterrupt] and ctrl_c.event.is_set()
        with pytest.raises(KeyboardInterrupt):
            progress(2, 3)
    assert calls == [1]
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # restored
