"""What a person sees: figures (the package :mod:`handeye.output.figures`, whose ``canvas`` module is the only one
importing ``matplotlib``), notebook display helpers, the book and the CLI."""
