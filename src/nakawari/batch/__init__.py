"""Whole cuts and episodes: match and inbetween every pair of keyframes, resumably.

:func:`prepare_batch` lists the pairs (consecutive keyframes in natural order, or a pairs
file) and checks each pair's manifest; :func:`run_batch` runs the pairs that are not
complete with :func:`run_pair` (serially, on a local process pool or on a Dask cluster,
see :func:`run_jobs`), writes ``report.json`` and assembles the sequence. The command is
``nakawari batch``; the output layout and the formats are in ``docs/batch.md``.

Every pair folder ``OUT/<a>__<b>/`` is exactly what ``nakawari match`` and ``nakawari
inbetween`` write into one folder, plus ``batch.json``, so the correction UI opens it and
corrections saved there are honoured by the next batch run.
"""

from ._driver import REPORT_FORMAT, BatchPlan, finish_batch, prepare_batch, report_document, run_batch
from ._manifest import MANIFEST_FORMAT, corrections_sha256, manifest_document, stale_reason
from ._plan import PAIR_SEPARATOR, Pair, consecutive_pairs, natural_key, pairs_from_rows, sort_naturally
from ._run import PairJob, PairOptions, PairResult, run_jobs, run_pair
from ._sequence import SEQUENCE_FORMAT, Slot, sequence_slots, write_sequence

__all__ = sorted(
    [
        "MANIFEST_FORMAT",
        "PAIR_SEPARATOR",
        "REPORT_FORMAT",
        "SEQUENCE_FORMAT",
        "BatchPlan",
        "Pair",
        "PairJob",
        "PairOptions",
        "PairResult",
        "Slot",
        "consecutive_pairs",
        "corrections_sha256",
        "finish_batch",
        "manifest_document",
        "natural_key",
        "pairs_from_rows",
        "prepare_batch",
        "report_document",
        "run_batch",
        "run_jobs",
        "run_pair",
        "sequence_slots",
        "sort_naturally",
        "stale_reason",
        "write_sequence",
    ]
)
