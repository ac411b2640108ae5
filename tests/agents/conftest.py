"""What the command-line tests of ``agents`` share."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import pytest


@pytest.fixture
def one_line_error(capsys) -> Callable[..., str]:
    """``one_line_error(main, argv, message)``: run the command line ``main(argv)``, which must
    end with status 2 and exactly one line on stderr holding ``message`` (no traceback);
    returns that line."""
    def check(main: Callable[[Sequence[str]], int], argv: Sequence[str], message: str) -> str:
        with pytest.raises(SystemExit) as exc:
            main(list(argv))
        assert exc.value.code == 2
        err = capsys.readouterr().err
        assert message in err and "Traceback" not in err, err
        assert err.count("\n") == 1, err
        return err

    return check
