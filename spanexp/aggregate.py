"""`python -m spanexp.aggregate` = `spanexp-aggregate`."""
from .cli.aggregate import main

if __name__ == "__main__":
    main()
