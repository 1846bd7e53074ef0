"""One simulation run, in parts: the stepper that only steps (:mod:`.stepper`), the probes that
record the channels of each layout (:mod:`.probes`), the stop conditions (:mod:`.stops`), the
energy ledger (:mod:`.ledger`), the summary computed afterwards from the records
(:mod:`.summary`) and checkpoints (:mod:`.checkpoint`). :func:`quiltroll.engine.simulate` glues
them together."""
