"""One headless Chromium for the web page's tests (scripts/setup installs Debian's chromium-headless-shell)."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from lighteditor.bench.browser import Browser, Page


@pytest.fixture(scope="session")
def browser() -> Iterator[Browser]:
    with Browser() as started:
        yield started


@pytest.fixture
def page(browser: Browser) -> Iterator[Page]:
    """A fresh tab (its own events), closed after the test."""
    tab = browser.page()
    yield tab
    browser.call("Target.closeTarget", {"targetId": tab.target})
