# alpha ablation preset
value: 0
