"""Campaigns: hundreds to thousands of closed-loop cases on Dask, results in Parquet, a report.

From Python::

    import uvms.campaign as uc
    spec = uc.load_campaign("campaigns/paper_robustness.yaml")
    uc.run_campaign(spec, "out/robustness", workers=2)   # or scheduler="tcp://HOST:8786"
    df = uc.results("out/robustness")                   # pandas DataFrame, one row per case
    table = uc.results_table("out/robustness")          # the same as a pyarrow Table
    summary = uc.summarize("out/robustness")            # success rates and percentiles
    uc.write_report("out/robustness")                   # summary.md and figures
    uc.replay(spec, df.case_id[0], "out/case")           # one case: full log and figures

The command line does the same: ``uvms campaign run|report|replay`` (see ``uvms campaign -h``).
The file format is described in :mod:`uvms.campaign.spec`, the metrics and statuses in
:mod:`uvms.campaign.runner`, the columns in :mod:`uvms.campaign.results`.
"""

from __future__ import annotations

from .report import replay, summarize, write_report
from .results import read_frame as results
from .results import read_table as results_table
from .runner import (
    LOCAL_CLUSTER_CONFIG,
    Payload,
    RunSummary,
    build_case,
    case_metrics,
    local_cluster,
    payload_of,
    run_batch,
    run_campaign,
    run_case,
    run_direct,
)
from .spec import (
    DEFAULT_SUCCESS,
    DISTRIBUTIONS,
    METRICS,
    CampaignError,
    CampaignSpec,
    Case,
    load_campaign,
    parse_campaign,
)
from .stats import wilson_interval

__all__ = [
    "DEFAULT_SUCCESS",
    "DISTRIBUTIONS",
    "LOCAL_CLUSTER_CONFIG",
    "METRICS",
    "CampaignError",
    "CampaignSpec",
    "Case",
    "Payload",
    "RunSummary",
    "build_case",
    "case_metrics",
    "load_campaign",
    "local_cluster",
    "parse_campaign",
    "payload_of",
    "replay",
    "results",
    "results_table",
    "run_batch",
    "run_campaign",
    "run_case",
    "run_direct",
    "summarize",
    "wilson_interval",
    "write_report",
]
