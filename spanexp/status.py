"""`python -m spanexp.status` = `spanexp-status`."""
from .cli.status import main

if __name__ == "__main__":
    main()
