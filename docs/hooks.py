"""mkdocs hook: the generated pages (obs_mujoco.docs_site) added to the build."""

from pathlib import Path

from mkdocs.structure.files import File, Files

from obs_mujoco.docs_site import pages, without_roles


def on_files(files: Files, config) -> Files:
    docs = Path(config["docs_dir"])
    for path, content in pages(docs, docs.parent).items():
        files.append(File.generated(config, path, content=content))
    return files


def on_page_content(html: str, page, config, files) -> str:
    return without_roles(html)
