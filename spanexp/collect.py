"""`python -m spanexp.collect` = `spanexp-collect`."""
from .cli.collect import main

if __name__ == "__main__":
    main()
