"""db_tools: host-side tools for libhandpose (database builder, evaluator).

`db_tools.libhandpose` binds the C library through ctypes, so that every
feature the tools compute comes from the same code that runs on the board.
"""
