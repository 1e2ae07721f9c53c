"""The operator's control station (SECS, thesis §2.3 and Appendix B).

Modules, one concern each: `state` (the station's model), `commands` (Table 2.3.1 keys),
`protocol` (PIVECS handlers and polling, after SECSMSGS.C / WPVSECS.C), `datafile` (the
1990 file and a CSV), `gamepad` (optional pygame hand controllers), `console` (textual
UI, Fig. 2.3.3), `headless` (scripted runs), `cli` (`astro-run`), `config` ([station]).
"""
