"""The one fork server (nopath.planning.forkserver) that the detector worker and the harness fork from."""

from nopath.planning import forkserver


def _child_modules(queue):
    import sys

    queue.put(sorted(m for m in forkserver.PRELOAD if m in sys.modules))


def test_context_is_one_configured_forkserver_context():
    ctx = forkserver.context()
    assert ctx is forkserver.context()
    assert ctx.get_start_method() == "forkserver"


def test_children_start_with_the_preloaded_modules():
    forkserver.warm_up()
    ctx = forkserver.context()
    queue = ctx.Queue()
    proc = ctx.Process(target=_child_modules, args=(queue,))
    proc.start()
    try:
        assert queue.get(timeout=120) == sorted(forkserver.PRELOAD)
    finally:
        proc.join(30)
    assert proc.exitcode == 0
