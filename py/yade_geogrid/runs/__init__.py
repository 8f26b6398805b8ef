"""Runs: one direct shear test with its checkpoints (direct_shear), the paper's campaign as a
batch table (campaign), a sample on its own (sample), the cost of a full-size sample
(estimate), the command line (cli) with its entry points for YADE (main, campaign_job)."""
