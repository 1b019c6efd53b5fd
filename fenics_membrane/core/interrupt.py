"""Whether Ctrl-C (or SIGTERM) has arrived: set by the CLI's signal handler.

A KeyboardInterrupt raised inside a PETSc callback (a SNES residual, Jacobian or shell
preconditioner) reaches Python as a PETSc.Error on petsc4py 3.22 (Debian 13); with this
flag the solver gives it back as the KeyboardInterrupt it was.
"""

pending = False
