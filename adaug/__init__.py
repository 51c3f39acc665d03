"""adaug: adaptive output-feedback augmentation of linear controllers.

The pipeline reads top to bottom: ``modeling`` (SymPy plants, relative degree, normal form,
uncertainties) -> ``synthesis`` (linear controller, reference model, observer, NN) ->
``verify`` (assumption certificates) and ``sim`` (compiled closed loops, FMUs, C code).
"""

__version__ = "0.1.0"
