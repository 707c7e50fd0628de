"""`python -m spanexp.train` = `spanexp-train`."""
from .cli.train import main

if __name__ == "__main__":
    main()
