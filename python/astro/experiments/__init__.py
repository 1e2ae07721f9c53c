"""The thesis's chapter 5 test programme in simulation (SPEC §5, §6; issue 7).

scenarios (the runs as data), metrics (pure numpy), targets (the SPEC §5 bands),
run (scenario → Rust closed-loop runner → metrics → judged), fit (simulator calibration),
report (report.md + figures), cli (`astro-experiments`), plot_file (`astro-plot`).
"""
