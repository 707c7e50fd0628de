"""`python -m spanexp.run` = `spanexp-run`."""
from .cli.run import main

if __name__ == "__main__":
    main()
