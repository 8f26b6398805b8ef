"""A run's data after the fact, with no YADE: its folder and state (run_folder), its CSV
records and their statistics (records), the figures (plots), the campaign's report (report),
the machine a figure was measured on (machine). Runs under a plain python3."""
