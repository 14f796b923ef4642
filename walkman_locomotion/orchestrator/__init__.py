"""`walkman run`: plan a scenario's graph, start each node as a process, stop all, summarize.

- `cli`: the `walkman` command; `launch`: which nodes start with which parameters;
  `registry`: the node key -> module and configuration table; `processes`: OS processes and
  their logs; `run`: one scenario run; `summary`: summary.json; `progress`: terminal output.
"""
