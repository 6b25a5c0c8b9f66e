# The planner service: uvicorn serving app.main:app on 0.0.0.0:8000 (the application `make run` serves on
# 127.0.0.1:8000 through `python -m app`). Other settings come from FFPLAN_* variables (app/settings.py).
FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1

RUN useradd --create-home --uid 10001 --shell /usr/sbin/nologin ffplan

WORKDIR /srv/ffplan

# Dependencies first, in their own cached layer: the runtime requirements of pyproject.toml, at the
# versions of constraints.txt (the lock `make run` and `make test` install from; `make lock` writes it).
COPY pyproject.toml constraints.txt ./
RUN python -c "import tomllib; print('\n'.join(tomllib.load(open('pyproject.toml', 'rb'))['project']['dependencies']))" \
        > /tmp/requirements.txt \
    && pip install --no-cache-dir -c constraints.txt -r /tmp/requirements.txt \
    && rm /tmp/requirements.txt

# Then the code.
COPY solver/ solver/
COPY schemas/ schemas/
COPY figures/ figures/
COPY app/ app/

USER 10001
EXPOSE 8000

HEALTHCHECK --interval=30s --timeout=5s --start-period=30s --retries=3 \
    CMD ["python", "-c", "import sys, urllib.request; sys.exit(urllib.request.urlopen('http://127.0.0.1:8000/healthz', timeout=4).status != 200)"]

# Two processes, as `make run` starts on a 2-core machine (FFPLAN_WORKERS: one per core, up to 4).
CMD ["python", "-m", "uvicorn", "app.main:app", "--host", "0.0.0.0", "--port", "8000", "--workers", "2", "--no-server-header"]
