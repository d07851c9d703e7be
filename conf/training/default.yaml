# How the learner runs (DESIGN §2a); both loops give the same numbers, bit for bit.
loop: null                # fused (the compiled loop, arena.backend=numba) or torchrl (the TorchRL modules, any backend);
                          # null: fused on numba, torchrl otherwise
