"""`mil falsify`: search parametric cut-ins for the ones that break a controller
(docs/falsify.md). :func:`mil.falsify.search.falsify` is the library entry point."""

#: The search strategies of :mod:`mil.falsify.optimizers` (here, without numpy: `mil --help`
#: lists them).
OPTIMIZERS = ("random", "random_log", "cma", "cma_bandit")
