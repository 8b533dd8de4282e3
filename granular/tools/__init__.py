"""The tools: jobs built on the engine, the scenes and the measurements.

A layer above the physics. The engine (``granular.Scene``, ``Simulation``, the contact
laws) advances balls; ``granular.scenes`` builds the source study's scenes and
``granular.measure`` turns a state into numbers; the tools run those scenes for a purpose
and report what they find. Each tool is a library function with plain keyword arguments;
the ``granular`` command (``granular.cli``) only parses its options and calls them.
Nothing below this layer imports from it, and nothing here imports the figures
(``granular.viz``) or the command line, which sit above it (tests/test_layers.py).

* ``collapse``: ``granular collapse``, a case of the source study beside the paper's PFC
  and laboratory values (Tables 4-5);
* ``demo``: ``granular demo``, balls poured into a box and the energy ledger;
* ``calibrate``: ``granular calibrate``, a parameter grid over cases 1-4 against the
  laboratory tests;
* ``sweep``: one function mapped over many jobs, on Dask or serially;
* ``liggghts``: ``granular export``, a scene as a LIGGGHTS deck, and dumps read back;
* ``bench``: ``granular bench``, speed, compile times, memory, scaling;
* ``bench_accuracy``: ``granular bench --accuracy``, error against wall time;
* ``bench_liggghts``: ``granular bench --vs-liggghts``, the same column in both engines.

The submodules are not imported here: ``import granular.tools.sweep`` loads what it
needs and no more. A tool that needs an optional dependency (an *extra* of
``granular-dem``: ``calibrate`` for Dask, ``liggghts`` for meshio) imports it when it
runs, and says which extra installs it when it is missing
(:class:`granular.errors.MissingExtraError`).
"""
