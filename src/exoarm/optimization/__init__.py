"""Tuning model parameters by simulation: BCMO (ask/tell and ``minimize``), objectives,
a resumable SQLite evaluation store, and baseline optimizers for comparison."""
