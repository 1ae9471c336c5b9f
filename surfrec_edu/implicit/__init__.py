"""Implicit and other methods (chapters 15-19).

``hoppe`` (signed distance to tangent planes), ``rbf`` (radial basis
functions), ``poisson`` (Poisson surface reconstruction), ``mls`` (moving
least squares) and ``ball_pivoting``.
"""
