"""A Ctrl-C inside a finaliser is neither lost nor printed: the sweep command stops at the next chunk.

Python raises `KeyboardInterrupt` at whatever the main thread runs; in a finaliser (dask's
``Future.__del__`` during garbage collection) it is printed as "Exception ignored", with a
traceback, and dropped. That is what made the LocalCluster Ctrl-C test fail now and then: first
the sweep ran to its end, then (once the next chunk raised it again) the traceback stayed on stderr.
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
        del obj  # the handler runs inside __del__: it must not raise there
        gc.collect()
        assert swallowed == [] and ctrl_c.event.is_set()
        with pytest.raises(KeyboardInterrupt):
            progress(2, 3)
    assert calls == [1]
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # restored


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_a_ctrl_c_outside_a_finaliser_stops_at_once():
    with _CtrlC() as ctrl_c:
        with pytest.raises(KeyboardInterrupt):
            os.kill(os.getpid(), signal.SIGINT)
            for _ in range(1000):  # the handler runs between two bytecodes of the main thread
                pass
        assert ctrl_c.event.is_set()
