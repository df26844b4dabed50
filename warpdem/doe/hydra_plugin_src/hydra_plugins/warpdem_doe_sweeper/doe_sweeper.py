from hydra.plugins.sweeper import Sweeper
class DoeSweeper(Sweeper):
    def __init__(self, **kw): pass
    def setup(self, *, hydra_context, task_function, config): pass
    def sweep(self, arguments): print("DOE SWEEPER", arguments)
