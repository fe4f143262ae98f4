"""Controller families (hand-coded STP skills, DDPG, CMA-ES, TD3, random, scripted), each
declared as a ``Family`` and registered in ``registry``; the protocol they share is
``base.Controller``."""
