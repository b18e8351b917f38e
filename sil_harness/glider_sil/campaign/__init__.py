"""Campaigns: many SIL missions from one file, flown on dask.distributed (spec: the members,
member: one member in its own network namespace, execute: Dask, report: report.md and plots,
faults: the fault library as a campaign, judged case by case)."""
