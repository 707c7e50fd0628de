"""Lightning's lines print once, in the root logger's format, and its advert not at all."""
import io
import logging
import warnings

from lightning.pytorch.utilities import rank_zero_info

from spanexp.pipeline.console import quiet_lightning


def test_lightning_lines_print_once_and_the_advert_not_at_all(capsys):
    root = logging.getLogger()
    own = logging.getLogger("lightning")
    kept_own, kept_level = list(own.handlers), root.level
    stream = io.StringIO()
    handler = logging.StreamHandler(stream)  # what Hydra's job logging gives the root logger
    handler.setFormatter(logging.Formatter("[%(name)s] %(message)s"))
    root.addHandler(handler)
    root.setLevel(logging.INFO)
    try:
        own.addHandler(logging.StreamHandler())  # Lightning's own, added when imported before Hydra
        quiet_lightning()
        quiet_lightning()
        rank_zero_info("GPU available: False, used: False")
        rank_zero_info("💡 Tip: For seamless cloud logging ... try installing [litlogger]")
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            quiet_lightning()
            warnings.warn("`isinstance(treespec, LeafSpec)` is deprecated, use ...")
            warnings.warn("Total length of `list` across ranks is zero. Please make sure")
            warnings.warn("something else")
    finally:
        root.removeHandler(handler)
        root.setLevel(kept_level)
        for h in list(own.handlers):
            own.removeHandler(h)
        for h in kept_own:
            own.addHandler(h)
    lines = stream.getvalue().splitlines()
    assert lines == ["[lightning.pytorch.utilities.rank_zero] GPU available: False, used: False"]
    assert "GPU available" not in capsys.readouterr().err
    assert [str(w.message) for w in caught] == ["something else"]
