batch_size: 4
val_episodes: 0       # episodes held out for a teacher-forced validation loss (0 = train on all)
num_workers: 0
