"""Controller families: hand-coded STP skills, DDPG, CMA-ES."""
