"""The keymap as data: ids, user remaps from keys.toml, and help coverage."""

import pytest

from inprofundis_tui.tui import keymap as K
from inprofundis_tui.tui.screens.help import help_markdown


def test_every_binding_has_a_unique_id_and_an_action():
    ids = [k.id for k in K.KEYS]
    assert len(ids) == len(set(ids))
    assert all(k.action and k.keys and k.description for k in K.KEYS)


def test_no_two_bindings_of_one_scope_share_a_key():
    seen = {}
    for k in K.KEYS:
        for key in k.keys.split(","):
            # app keys reach every screen except where a dialog deliberately shadows them
            for scope in {k.scope} | ({"app"} if k.scope in ("cave", "title") else set()):
                other = seen.get((scope, key))
                assert other is None or other == k.id, f"{key} bound to {other} and {k.id}"
            seen[(k.scope, key)] = k.id


def test_parse_keymap_accepts_strings_lists_and_tables():
    text = '[keys]\n"cursor.left" = "a,left"\nquit = ["x"]\n[keys.sim]\npause = "p"\n'
    assert K.parse_keymap(text) == {"cursor.left": "a,left", "quit": "x", "sim.pause": "p"}


@pytest.mark.parametrize(
    "text, message",
    [
        ("[keys]\nnope = 'a'\n", "unknown binding id 'nope'"),
        ("[keys]\nquit = 3\n", "keys must be a string"),
        ("[keys]\nquit = ''\n", "empty key name"),
        ("[keys\n", "keys.toml:"),
        ("[other]\n", "unknown section"),
    ],
)
def test_parse_keymap_errors_are_one_line(text, message):
    with pytest.raises(K.KeymapError) as e:
        K.parse_keymap(text, "keys.toml")
    assert message in str(e.value) and "\n" not in str(e.value)


def test_config_path_follows_xdg(tmp_path):
    assert K.config_path({"XDG_CONFIG_HOME": str(tmp_path)}) == tmp_path / "inprofundis" / "keys.toml"
    assert K.config_path({"INPROFUNDIS_KEYS": "/x/k.toml"}).as_posix() == "/x/k.toml"


def test_help_lists_every_binding_id_with_the_keys_in_force():
    eff = K.effective_keys({"sim.pause": "p"})
    md = help_markdown(eff, ascii_only=False)
    for k in K.KEYS:
        assert f"`{k.id}`" in md
    assert "| `p` | Pause / resume |" in md
