"""Lightning's console lines once each, and without the lines that say nothing about the run.

Lightning gives its `lightning` logger a handler of its own when it is imported before anything
configures logging; under Hydra, which configures the root logger afterwards, every Lightning
line then prints twice (once as `INFO: ...`, once in Hydra's format, which also goes to the job's
log file). It also prints an advert for a cloud logger at every fit, and two warnings that are
expected here: one from its own use of torch's pytree API, one because the recipe keeps no
validation split (`data.val_episodes: 0`), so the validation loader is empty on purpose.
"""
from __future__ import annotations

import logging
import warnings

EXPECTED_WARNINGS = (
    r"`isinstance\(treespec, LeafSpec\)` is deprecated",
    r"Total length of `list` across ranks is zero",
)
ADVERT = "💡 Tip:"


class _NoAdvert(logging.Filter):
    def filter(self, record: logging.LogRecord) -> bool:
        return not str(record.msg).startswith(ADVERT)


_NO_ADVERT = _NoAdvert()


def quiet_lightning() -> None:
    """Once Hydra (or anything) has given the root logger a handler, let Lightning's lines go
    there alone; drop the advert and the expected warnings. Safe to call more than once."""
    if logging.getLogger().handlers:
        own = logging.getLogger("lightning")
        for handler in list(own.handlers):
            own.removeHandler(handler)
    logging.getLogger("lightning.pytorch.utilities.rank_zero").addFilter(_NO_ADVERT)  # where the advert is logged
    for message in EXPECTED_WARNINGS:
        warnings.filterwarnings("ignore", message=message)
