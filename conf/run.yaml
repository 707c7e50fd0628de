# spanexp-run: the whole job, every stage cached: collect -> train -> eval -> result.json.
# Built-in quick default (the README's main command): picking, SPAN, a short training,
# 3 trials per position. The sweeps use trainer=default eval=default (the paper protocol).
defaults:
  - eval
  - override trainer: quick
  - override eval: quick
  - _self_

