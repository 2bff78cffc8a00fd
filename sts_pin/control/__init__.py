"""Controllers: the CNS's COM PD (model-V) and the per-joint PIDs (model-A)."""
