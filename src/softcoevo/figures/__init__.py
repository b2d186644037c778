"""The paper's figures (Fig. 1-3) and two extra views (animation, phase map), drawn from result files."""
