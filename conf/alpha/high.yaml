# alpha ablation preset
value: 10
