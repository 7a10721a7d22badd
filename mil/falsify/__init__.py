"""`mil falsify`: search parametric cut-ins for the ones that break a controller
(docs/falsify.md). :func:`mil.falsify.search.falsify` is the library entry point."""
