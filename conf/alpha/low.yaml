# alpha ablation preset
value: 0.1
