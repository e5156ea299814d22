"""Resource-location URIs given to fmi2Instantiate (SPEC §2).

Both FMUs read their default vehicle data file ``resources/hev_default.toml`` at
initialisation, so a resource location is only good if initialisation succeeds. The URI forms
masters use must all work: ``file:///abs``, ``file:/abs``, ``file:////abs``,
``file://localhost/abs``, with or without a trailing slash, percent-encoded, for folders whose
names have spaces and non-ASCII characters. A location without the data file makes
fmi2ExitInitializationMode fail with a message naming the file.
"""

import urllib.parse
from pathlib import Path

import pytest

from conftest import DEFAULT_DATA_FILE, FAILED, OK, copy_unzipped, expect_error


def quoted(path: Path) -> str:
    """The percent-encoded absolute path (RFC 3986), as in a file URI."""
    return urllib.parse.quote(str(path), safe="/")


URI_FORMS = {
    "file_triple_slash": lambda p: "file://" + quoted(p),
    "file_single_slash": lambda p: "file:" + quoted(p),
    "file_quadruple_slash": lambda p: "file:///" + quoted(p),
    "file_localhost": lambda p: "file://localhost" + quoted(p),
    "trailing_slash": lambda p: "file://" + quoted(p) + "/",
    "pathlib_as_uri": lambda p: p.as_uri(),
}


def instantiated_resources(inst) -> str:
    """The resource folder the FMU reports in its "instantiated ..." event message."""
    for message in inst.log.messages():
        if message.startswith("instantiated ") and "resources: " in message:
            return message.split("resources: ", 1)[1]
    raise AssertionError(f"no 'instantiated' event logged:\n{inst.log.text()}")


def check_initialises_from(inst, uri: str, folder: Path) -> None:
    assert inst.instantiate(resource_uri=uri, logging_on=True), inst.log.text()
    assert Path(instantiated_resources(inst)) == folder
    inst.setup(0.0, 1.0)
    inst.enter_init()
    inst.exit_init()
    inst.step(0.1)
    # The data file was read from the folder (both FMUs log the load as an event).
    assert any("vehicle data loaded" in m for m in inst.log.messages()), inst.log.text()


@pytest.mark.parametrize("form", sorted(URI_FORMS))
def test_uri_forms_of_the_resources_folder(new_instance, any_fmu, form):
    folder = any_fmu.unzipdir / "resources"
    uri = URI_FORMS[form](folder)
    assert uri.startswith("file:")
    check_initialises_from(new_instance(any_fmu), uri, folder)


@pytest.mark.parametrize(
    "folder_name",
    ["FMU with spaces äöü ß", "Résumé 東京 ✓", "odd #chars% & 'quotes'"],
    ids=["space_umlauts", "non_ascii", "reserved_chars"],
)
@pytest.mark.parametrize("form", ["file_triple_slash", "file_single_slash", "pathlib_as_uri"])
def test_unzipped_copy_in_a_folder_with_special_characters(new_instance, any_fmu, tmp_path, folder_name, form):
    root = copy_unzipped(any_fmu, tmp_path / folder_name / any_fmu.model_id)
    folder = root / "resources"
    uri = URI_FORMS[form](folder)
    # The encoded URI is plain ASCII without spaces, as RFC 3986 requires.
    assert uri.isascii() and " " not in uri
    # Load the binary from the copy too, as a master that unpacked the FMU there would.
    inst = new_instance(any_fmu, unzipdir=root)
    check_initialises_from(inst, uri, folder)


def test_empty_resource_folder_fails_initialisation_naming_the_data_file(new_instance, any_fmu, tmp_path):
    empty = tmp_path / "empty resources"
    empty.mkdir()
    inst = new_instance(any_fmu)
    assert inst.instantiate(resource_uri=empty.as_uri()), inst.log.text()
    status = inst.exit_init_status()
    record = expect_error(status, inst.log, DEFAULT_DATA_FILE)
    assert str(empty) in record.message
    # Not initialised: stepping is refused, and fmi2Reset recovers the instance.
    assert inst.do_step(0.0, 0.1) in FAILED
    assert inst.raw("fmi2Reset", inst.c) == OK


@pytest.mark.parametrize(
    "uri",
    [None, "", "http://example.invalid/resources", "file://remotehost/share/resources", "file:///bad%zzescape"],
    ids=["null", "empty", "http", "remote_host", "bad_escape"],
)
def test_unusable_resource_location_fails_at_initialisation(new_instance, any_fmu, uri):
    """Instantiation still succeeds (the FMU might not need resources with other parameters),
    but initialisation needs the default data file and must say why it cannot have it."""
    inst = new_instance(any_fmu)
    assert inst.instantiate(resource_uri=uri), inst.log.text()
    status = inst.exit_init_status()
    expect_error(status, inst.log, "fmi2ExitInitializationMode", DEFAULT_DATA_FILE)


def test_unusable_resource_location_is_fine_with_an_explicit_param_file(new_instance, any_fmu):
    """With param_file set, the resources are not needed, so a bad location is no error."""
    data_file = any_fmu.unzipdir / "resources" / DEFAULT_DATA_FILE
    inst = new_instance(any_fmu)
    assert inst.instantiate(resource_uri="http://example.invalid/resources"), inst.log.text()
    inst.initialize(param_file=str(data_file))
    inst.step(0.1)
