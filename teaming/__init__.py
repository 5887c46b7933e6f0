"""teaming: a PyBullet simulator of human-robot teaming (Javdani et al., IJRR 2018).

Layers import downward only: ``inference`` (numpy) <- ``sim`` (PyBullet, FCL)
<- ``human``, ``task``, ``schedulers`` <- ``episode`` <- ``study`` <- ``run``.
"""

__version__ = "0.1.0"
